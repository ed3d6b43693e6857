<!--
  The table scene the arm (baxter_left_arm.xml) and one object are composed into by
  simgrasp/sim/world.py with mujoco.MjSpec.

  World frame = Baxter's torso frame: x forward, y to the robot's left, z up, metres.
  The table top is the plane z = 0 and covers x in [0.33, 1.05], y in [-0.35, 0.80]; the
  30 cm x 30 cm workspace is centred at (0.60, 0.25). The floor lies 0.90 m below.

  Physics options are the ones the grasps were tuned with (elliptic friction cones,
  impratio 10, a few noslip iterations against creep); world.py may override the
  timestep from its WorldConfig.
-->
<mujoco model="table_workspace">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"
          noslip_iterations="2"/>
  <size memory="20M"/>

  <visual>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.3 0.3 0.3" specular="0.05 0.05 0.05"/>
    <quality shadowsize="2048"/>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture name="floor_grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.55 0.55 0.57" rgb2="0.45 0.45 0.47"/>
    <material name="floor" texture="floor_grid" texrepeat="8 8"/>
    <material name="table_top" rgba="0.70 0.68 0.64 1" specular="0.1"/>
    <material name="table_leg" rgba="0.35 0.3 0.25 1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.6 0.0 2.0" dir="0 0.1 -1" diffuse="0.4 0.4 0.4"
           castshadow="true"/>
    <light name="fill" pos="1.5 1.0 1.5" dir="-0.6 -0.4 -0.7" diffuse="0.25 0.25 0.25"
           castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 -0.9" material="floor"
          contype="1" conaffinity="1"/>
    <body name="table">
      <geom name="table_top" type="box" size="0.36 0.575 0.025" pos="0.69 0.225 -0.025"
            material="table_top" contype="1" conaffinity="1" friction="0.8 0.005 0.0001"/>
      <geom name="table_leg_0" type="box" size="0.025 0.025 0.4375" pos="0.37 -0.31 -0.4875"
            material="table_leg" contype="0" conaffinity="0"/>
      <geom name="table_leg_1" type="box" size="0.025 0.025 0.4375" pos="1.01 -0.31 -0.4875"
            material="table_leg" contype="0" conaffinity="0"/>
      <geom name="table_leg_2" type="box" size="0.025 0.025 0.4375" pos="0.37 0.76 -0.4875"
            material="table_leg" contype="0" conaffinity="0"/>
      <geom name="table_leg_3" type="box" size="0.025 0.025 0.4375" pos="1.01 0.76 -0.4875"
            material="table_leg" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
