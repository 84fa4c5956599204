# Franka Emika Panda hand. Frame: origin at the hand's flange face, +z approach, fingers close along x.
# Every number is derived in README.md beside this file.
name: franka_panda
description: Franka Emika Panda hand with the standard fingers.
max_width: 0.080
min_width: 0.0
symmetric: true
pad:
  width: 0.0175
  length: 0.0185
  thickness: 0.0060
finger:
  thickness: 0.0205
  width: 0.0210
  base_z: 0.0584
  inset: 0.0
# the hand body: boxes fitted to Franka's collision mesh of the hand (fit_palm.py beside this file)
palm:
  - {center: [-0.04365, 0.00002, -0.02167], size: [0.11082, 0.02645, 0.0085]}
  - {center: [-0.02193, 0.00003, -0.01392], size: [0.1623, 0.04518, 0.007]}
  - {center: [-0.00354, 0.00001, 0.00433], size: [0.20089, 0.06325, 0.0295]}
  - {center: [-0.00192, -0.00001, 0.02683], size: [0.20227, 0.05669, 0.0155]}
  - {center: [-0.00082, 0.0, 0.04233], size: [0.20231, 0.04889, 0.0155]}
  - {center: [-0.00024, 0.0, 0.05802], size: [0.20132, 0.04109, 0.01589]}
kinematics:
  type: prismatic
  tcp_z: 0.1034
mass: 0.73
closing_force: 70.0
force_range: [0.0, 140.0]
# ACRONYM's Panda frame is ours: its collision mesh's hand origin is the flange face, +z approach,
# fingers along x (README, "ACRONYM frame").
acronym:
  type: panda
  gripper_from_acronym: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
