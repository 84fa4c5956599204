# config.yaml with soft pads: bench/perf/bench_default_run.py --config bench/configs/default_soft.yaml
# graspfactory configuration: science only (what is computed). Every key is described, with its
# default, in workflow/graspfactory/schemas/config.schema.yaml; keys left out take those defaults.
seed: 0
manifest: ../../data/objects/manifest.tsv     # the thirteen embedded default objects
grippers: [franka_panda, robotiq_2f85]
gripper_dir: ../../data/grippers

repair:                   # cascade: kept -> light fixes -> remesh projected onto the input -> reject
  skip_if_watertight: true
  max_hausdorff_rel: 0.05
  max_chamfer_rel: 0.005
  max_offset_mm: 0.2      # absolute: an offset goes twice into a grasp's width
  max_bbox_growth_mm: 0.2
  max_volume_change: 0.15

decimate:
  reduction: 0.6          # fraction of faces REMOVED (the paper's factor 0.6)
  on_failure: keep

sample:
  points: 1000
  rays_per_point: 3
  cone_angle_deg: 30
  rotations: 4
  meshes: [repaired, decimated]

collide:
  clearance: 0.005

cluster:
  n_clusters: {franka_panda: 2000, robotiq_2f85: 5000}
  linkage: average
  symmetric: true
  translation_point: tcp
  rotation_scale: 0.05

evaluate:                 # physics in SAPIEN; each setting's source is in the schema
  pad_model: soft        # the one change from config.yaml: soft pads (docs/protocol.md), SAPIEN only so far
  max_grasps: {franka_panda: 24, robotiq_2f85: 24}   # 24 x 5 trials per object: the default run within 20 min on 2 cores
  friction: 0.5           # Dex-Net's robust-metric mean, Isaac Lab's default material
  mass: null              # each object's own: its material's density x its repaired volume
  material: steel
  robust: {trials: 5, threshold: 0.5}   # p = fraction of 5 seeded trials held; success = p >= 0.5
