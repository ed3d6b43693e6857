<!--
  A Baxter-like torso and LEFT arm with a parallel two-finger gripper.

  Kinematics and joint limits follow Rethink's baxter_description URDF. Every joint turns
  about its own local z axis. A URDF joint origin "xyz / rpy" becomes the child body's
  pos / quat here; URDF rpy is fixed-axis roll-pitch-yaw, R = Rz(y) Ry(p) Rx(r), so
    rpy (0, 0, 0)        -> quat 1 0 0 0
    rpy (-pi/2, 0, 0)    -> quat 0.70710678 -0.70710678 0 0
    rpy (pi/2, 0, pi/2)  -> quat 0.5 0.5 0.5 0.5
    rpy (-pi/2, -pi/2, 0)-> quat 0.5 -0.5 -0.5 -0.5
    rpy (0, 0, pi/4)     -> quat 0.92387953 0 0 0.38268343   (left arm mount, yaw +45 deg)
  tests/sim/test_world.py checks the compiled forward kinematics against an independent
  numpy chain of these URDF transforms.

  Frames and units: metres, radians; the world frame is Baxter's torso frame (x forward,
  z up). The gripper's site "tcp" sits at the centre between the finger pads; its z axis
  is the approach direction (out of the palm toward the fingertips), its x axis the jaw
  (finger slide) axis. Opening = distance between the pad faces = left + right finger
  joint positions (0 closed .. 0.11 m).

  Collision groups: arm and gripper geoms have contype 2 / conaffinity 1, so they collide
  with the table and objects (contype 1 / conaffinity 1) but never with each other.
  Link masses are Baxter's; gravity is compensated on every arm body (gravcomp), so the
  position actuators only track the IK targets.
-->
<mujoco model="baxter_left_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"
          noslip_iterations="2"/>

  <default>
    <default class="torso">
      <geom type="box" contype="0" conaffinity="0" rgba="0.25 0.25 0.27 1"/>
    </default>
    <default class="link">
      <geom type="capsule" contype="2" conaffinity="1" rgba="0.75 0.12 0.1 1"/>
      <joint axis="0 0 1" armature="0.1" damping="1" frictionloss="0"/>
      <position dampratio="1"/>
    </default>
    <default class="gripper">
      <geom type="box" contype="2" conaffinity="1" rgba="0.2 0.2 0.22 1"/>
      <default class="finger_joint">
        <joint type="slide" range="0 0.055" damping="60" armature="0.01"/>
      </default>
      <default class="pad">
        <geom type="box" size="0.003 0.010 0.02" condim="4" friction="1.5 0.05 0.0001"
              solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.1 0.6 0.9 1" mass="0.01"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" childclass="torso">
      <geom name="pedestal" size="0.13 0.13 0.45" pos="-0.04 0 -0.48"/>
      <geom name="torso_box" size="0.12 0.16 0.22" pos="-0.04 0 0.2"/>
      <geom name="head_neck" type="cylinder" size="0.04 0.08" pos="0.0 0 0.5"/>

      <body name="left_arm_mount" pos="0.024645 0.219645 0.118588"
            quat="0.92387953 0 0 0.38268343">
        <body name="left_upper_shoulder" pos="0.055695 0 0.011038" childclass="link"
              gravcomp="1">
          <joint name="left_s0" range="-1.70168 1.70168"/>
          <geom name="left_upper_shoulder_geom" fromto="0 0 0 0 0 0.27035" size="0.065"
                mass="5.70044"/>
          <geom name="left_upper_shoulder_off" fromto="0 0 0.27035 0.069 0 0.27035"
                size="0.06" mass="0.01"/>

          <body name="left_lower_shoulder" pos="0.069 0 0.27035"
                quat="0.70710678 -0.70710678 0 0" gravcomp="1">
            <joint name="left_s1" range="-2.147 1.047"/>
            <geom name="left_lower_shoulder_geom" fromto="0 0 0 0.102 0 0" size="0.06"
                  mass="3.22698"/>

            <body name="left_upper_elbow" pos="0.102 0 0" quat="0.5 0.5 0.5 0.5"
                  gravcomp="1">
              <joint name="left_e0" range="-3.05418 3.05418"/>
              <geom name="left_upper_elbow_geom" fromto="0 0 0 0 0 0.26242" size="0.055"
                    mass="4.31272"/>
              <geom name="left_upper_elbow_off" fromto="0 0 0.26242 0.069 0 0.26242"
                    size="0.05" mass="0.01"/>

              <body name="left_lower_elbow" pos="0.069 0 0.26242"
                    quat="0.5 -0.5 -0.5 -0.5" gravcomp="1">
                <joint name="left_e1" range="-0.05 2.618"/>
                <geom name="left_lower_elbow_geom" fromto="0 0 0 0.10359 0 0" size="0.05"
                      mass="2.07206"/>

                <body name="left_upper_forearm" pos="0.10359 0 0" quat="0.5 0.5 0.5 0.5"
                      gravcomp="1">
                  <joint name="left_w0" range="-3.059 3.059"/>
                  <geom name="left_upper_forearm_geom" fromto="0 0 0 0 0 0.2707"
                        size="0.045" mass="2.24665"/>
                  <geom name="left_upper_forearm_off" fromto="0 0 0.2707 0.01 0 0.2707"
                        size="0.04" mass="0.01"/>

                  <body name="left_lower_forearm" pos="0.01 0 0.2707"
                        quat="0.5 -0.5 -0.5 -0.5" gravcomp="1">
                    <joint name="left_w1" range="-1.5708 2.094"/>
                    <geom name="left_lower_forearm_geom" fromto="0 0 0 0.115975 0 0"
                          size="0.04" mass="1.60979"/>

                    <body name="left_wrist" pos="0.115975 0 0" quat="0.5 0.5 0.5 0.5"
                          gravcomp="1">
                      <joint name="left_w2" range="-3.059 3.059"/>
                      <geom name="left_wrist_geom" fromto="0 0 0 0 0 0.08" size="0.035"
                            mass="0.35093"/>

                      <body name="left_hand" pos="0 0 0.11355" childclass="gripper"
                            gravcomp="1">
                        <geom name="hand_mount" type="cylinder" size="0.035 0.017"
                              pos="0 0 -0.017" mass="0.15"/>
                        <geom name="palm" size="0.075 0.03 0.02" pos="0 0 0.02" mass="0.4"/>
                        <site name="tcp" pos="0 0 0.11" size="0.006" rgba="1 0.9 0 1"
                              group="4"/>

                        <body name="left_finger" pos="0 0 0.04" gravcomp="1">
                          <joint name="left_finger_slide" class="finger_joint" axis="1 0 0"/>
                          <geom name="left_finger_geom" size="0.003 0.010 0.045"
                                pos="0.009 0 0.045" mass="0.05"/>
                          <geom name="left_pad" class="pad" pos="0.003 0 0.07"/>
                        </body>
                        <body name="right_finger" pos="0 0 0.04" gravcomp="1">
                          <joint name="right_finger_slide" class="finger_joint"
                                 axis="-1 0 0"/>
                          <geom name="right_finger_geom" size="0.003 0.010 0.045"
                                pos="-0.009 0 0.045" mass="0.05"/>
                          <geom name="right_pad" class="pad" pos="-0.003 0 0.07"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- length = opening between the pad faces [m] -->
    <fixed name="gripper_opening">
      <joint joint="left_finger_slide" coef="1"/>
      <joint joint="right_finger_slide" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- the fingers move symmetrically about the tcp -->
    <joint joint1="right_finger_slide" joint2="left_finger_slide" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position class="link" name="left_s0" joint="left_s0" kp="1500" forcerange="-50 50"
              ctrlrange="-1.70168 1.70168"/>
    <position class="link" name="left_s1" joint="left_s1" kp="1500" forcerange="-50 50"
              ctrlrange="-2.147 1.047"/>
    <position class="link" name="left_e0" joint="left_e0" kp="800" forcerange="-50 50"
              ctrlrange="-3.05418 3.05418"/>
    <position class="link" name="left_e1" joint="left_e1" kp="800" forcerange="-50 50"
              ctrlrange="-0.05 2.618"/>
    <position class="link" name="left_w0" joint="left_w0" kp="300" forcerange="-15 15"
              ctrlrange="-3.059 3.059"/>
    <position class="link" name="left_w1" joint="left_w1" kp="300" forcerange="-15 15"
              ctrlrange="-1.5708 2.094"/>
    <position class="link" name="left_w2" joint="left_w2" kp="300" forcerange="-15 15"
              ctrlrange="-3.059 3.059"/>
    <!-- target opening [m]; a negative target squeezes with the full force limit -->
    <position name="gripper" tendon="gripper_opening" kp="2000" dampratio="1"
              ctrlrange="-0.03 0.11" forcerange="-45 45"/>
  </actuator>
</mujoco>
