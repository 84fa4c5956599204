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
palm:
  - center: [0.0, 0.0, 0.02005]
    size: [0.2044, 0.0632, 0.0919]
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
