# Figures the docs cite rather than measure, each with its source. Rendered into the pages by
# bench/render_docs.py (<!-- fig cited KEY.value FORMAT -->) and listed on docs/results.md.
franka_finger_speed:
  what: Franka hand, closing speed per finger
  value: 50
  unit: mm/s
  source: "Franka Emika hand data as quoted by secondary sources (the schema's evaluate.close_time); no primary datasheet read here"
robotiq_2f85_speed_min:
  what: Robotiq 2F-85, closing speed, lower end of the range
  value: 20
  unit: mm/s
  source: "Robotiq 2F-85 manual, as quoted by secondary sources (the schema's evaluate.close_time); per finger or per gap not said"
robotiq_2f85_speed_max:
  what: Robotiq 2F-85, closing speed, upper end of the range
  value: 150
  unit: mm/s
  source: "Robotiq 2F-85 manual, as quoted by secondary sources (the schema's evaluate.close_time); per finger or per gap not said"
paper_panda_feasible_fraction:
  what: GraspFactory paper, Franka Panda grasps labelled feasible by Isaac Sim (12.2 M of 29.38 M evaluated)
  value: 41.5
  unit: "%"
  source: "GraspFactory paper, dataset comparison table (12.2M/29.38M feasible/evaluated, 14,690 objects)"
paper_2f85_feasible_fraction:
  what: GraspFactory paper, Robotiq 2F-85 grasps labelled feasible by Isaac Sim (97.1 M of 164.16 M evaluated)
  value: 59.1
  unit: "%"
  source: "GraspFactory paper, dataset comparison table (97.1M/164.16M feasible/evaluated, 33,710 objects)"
paper_split_train:
  what: "GraspFactory paper: objects in the training set of its Franka Panda model"
  value: 12903
  unit: objects
  source: "GraspFactory paper, Section 3.5 (Model Training); ../shared/paper/graspfactory.tex"
paper_split_val:
  what: "GraspFactory paper: objects in the validation set"
  value: 1434
  unit: objects
  source: "GraspFactory paper, Section 3.5 (Model Training); ../shared/paper/graspfactory.tex"
paper_split_test:
  what: "GraspFactory paper: objects held out as the test set"
  value: 353
  unit: objects
  source: "GraspFactory paper, Section 3.5 (Model Training); ../shared/paper/graspfactory.tex"
rigid_punch_twist_over_uniform:
  what: "Twist lever of a rigid flat circular punch on an elastic half-space over a uniformly pressed disc's: (pi a / 4) / (2 a / 3), the most a real flat pad's pressure gives"
  value: 1.18
  unit: "-"
  source: "K. L. Johnson, Contact Mechanics (1985), ch. 3 (Boussinesq's pressure under a rigid flat punch, p = P / (2 pi a sqrt(a^2 - r^2))); the ratio computed from it"
pad_twist_band_low:
  what: "The lower end of the band a flat pad's twist capacity must lie in, over its overlap region's under uniform pressure"
  value: 0.88
  unit: "-"
  source: "the project's acceptance band for a pad contact model (the issue 'Labels a real hand would give'): 1 minus the 12% by which the rigid punch's 1.18 lies above 1"
