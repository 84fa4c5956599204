# Robotiq 2F-85. Frame: origin at the coupling face, +z approach, fingers close along x.
# Every number is derived in README.md beside this file.
name: robotiq_2f85
description: Robotiq 2F-85 adaptive gripper, parallel pinch (fingertip) mode.
max_width: 0.085
min_width: 0.0
symmetric: true
pad:  # the fingertip box of Robotiq's description (MJCF `fingertip_collision`)
  width: 0.022
  length: 0.0375
  thickness: 0.00635
# Boxes fitted to the real link meshes (robosuite 1.5.2's arg2f_85 collision meshes, MIT) by
# fit_links.py beside this file; README.md gives the frames.
palm:  # the base link
  - {center: [0.0, 0.0, 0.02051], size: [0.08282, 0.075, 0.0465]}
  - {center: [0.0, 0.0, 0.05326], size: [0.08489, 0.06337, 0.019]}
  - {center: [0.0, 0.0, 0.06901], size: [0.07946, 0.04555, 0.0125]}
  - {center: [0.0, 0.0, 0.08263], size: [0.06135, 0.03383, 0.01474]}
links:
  pad:  # the inner finger, which carries the pad (frame: the pad's inner face centre)
    - {center: [0.01624, 0.0, -0.02642], size: [0.0299, 0.015, 0.024]}
    - {center: [0.01276, 0.0, -0.00792], size: [0.02148, 0.0148, 0.013]}
    - {center: [0.01081, 0.0, 0.00534], size: [0.0134, 0.01441, 0.01351]}
  cranks:  # the parallelogram's real cranks, each turning by the driver angle q about its joint
    - name: outer_knuckle  # the outer knuckle and the outer finger fixed to it
      pivot: [0.0306, 0.0549]
      boxes:
        - {center: [0.001, 0.0, 0.00033], size: [0.01797, 0.01823, 0.017], pitch: 1.5329}
        - {center: [0.02421, 0.0, 0.00123], size: [0.02318, 0.024, 0.02945], pitch: 1.5329}
        - {center: [0.03456, 0.0, 0.01946], size: [0.01204, 0.027, 0.05952], pitch: 0.1298}
    - name: inner_knuckle
      pivot: [0.0127, 0.06142]
      boxes:
        - {center: [0.01856, 0.0, 0.02173], size: [0.01213, 0.039, 0.06915], pitch: 0.7091}
kinematics:
  type: four_bar
  gap_offset: 0.01081
  gap_cos: 0.0752
  gap_sin: 0.086
  q_max: 0.8
  tcp_z_open: 0.13032
mass: 0.925
closing_force: 100.0
force_range: [20.0, 235.0]
