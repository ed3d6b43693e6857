"""The simulated world: scene assembly, objects, camera and depth model, calibration."""
