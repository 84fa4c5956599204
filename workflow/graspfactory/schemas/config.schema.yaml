$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  graspfactory configuration. Science only: what is computed, never where or how fast. Every key
  has a default, filled in by validation (snakemake.utils.validate, or graspfactory.config.load_config).
  Lengths are metres, angles degrees unless the key says otherwise.
type: object
additionalProperties: false
properties:
  seed:
    type: integer
    minimum: 0
    default: 0
    description: >
      Root seed. Each job's generator is SeedSequence([seed, hash(object_id), stage, ...]), so a
      result never depends on job order, --cores or which other objects are in the run.
  manifest:
    type: string
    default: data/objects/manifest.tsv
    description: >
      Object manifest (TSV: object_id, path, sha256, units, source, license); paths relative to
      the manifest's folder. `graspfactory manifest DIR --units mm` writes one for a folder.
  grippers:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    default: [franka_panda, robotiq_2f85]
    description: Gripper folders under gripper_dir to generate grasps for.
  gripper_dir:
    type: string
    default: data/grippers
    description: Folder holding one sub-folder per gripper (gripper.yaml + README).
  repair:
    type: object
    additionalProperties: false
    default: {}
    description: >
      A cascade, least change first (graspfactory.mesh.repair): keep a closed, consistently wound
      manifold as it is; else light fixes that move no surface (merge near vertices, drop degenerate
      and duplicate faces, fix the winding, MeshFix hole filling); else the paper's watertight
      manifold remesh (Huang et al. 2018, "Robust Watertight Manifold Surface Generation", via
      point-cloud-utils' make_mesh_watertight) at a resolution from the part's feature size,
      projected back onto the input; else reject. Each result is checked against the input, in
      relative and absolute terms; the record says which step was taken and every figure.
    properties:
      skip_if_watertight:
        type: boolean
        default: true
        description: Keep a mesh that is already watertight, manifold and consistently wound as it is (the checks still run).
      light_fix:
        type: boolean
        default: true
        description: Try the light fixes (step 2) before the remesh; false goes from kept straight to the remesh.
      merge_tolerance_rel:
        type: number
        minimum: 0
        default: 1.0e-6
        description: >
          Light fix: vertices closer than this fraction of the bounding-box diagonal are merged (0.1 um on
          a 10 cm part). STL stores float32 coordinates (7 significant digits) and exporters commonly write
          6, so copies of one vertex differ by up to about 1e-6 of the part's size; real features are
          orders of magnitude larger.
      light_tolerance_rel:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
        description: >
          The light fixes must keep the input's surface on the result: an input sample is on it when within
          this fraction of the diagonal (10 um on a 10 cm part), far below what a grasp can feel and far
          above MeshFix's own rounding of the vertices (under 1e-6 m, measured); a sample further than this
          counts as moved or removed (light_max_removed_fraction bounds their share).
      light_max_removed_fraction:
        type: number
        minimum: 0
        maximum: 1
        default: 0.01
        description: >
          The light fixes are accepted while at most this fraction of the input's surface samples lies off
          the result (further than light_tolerance_rel). MeshFix's cleaning drops the faces around
          self-intersections and small stray components (scan debris inside a YCB can); more than 1% of the
          surface gone is a change of shape, left to the remesh. Samples on a dropped body of no volume (an
          open sheet, which MeshFix closes as two layers back to back and which encloses no solid) are
          counted apart (record.bodies_dropped.input_surface_on_them, why): what their loss costs is bounded
          by the Chamfer, Hausdorff, offset and bounding-box checks, all measured against the whole input.
      max_new_surface_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
        description: >
          Reject a result of which more than this fraction of the area is new surface (hole patches of the
          light step, remesh vertices too far from the input to be projected). An open can's end is about 13%
          of its area, a plate exported without its top face 44%; more than half invented is guesswork.
      cells_per_feature:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: >
          Remesh: octree cell = feature size / this. The feature size is the 5th percentile of the part's
          wall thickness and gap width (rays along the normals from surface samples); the flood fill of the
          Manifold algorithm needs a gap about two cells wide to enter it and a wall two cells thick to
          keep its two sides apart.
      feature_percentile:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 5
        description: Percentile of the sampled thicknesses and gap widths taken as the feature size (a low one, so that thin walls and narrow slots count, but not the few samples at sharp corners).
      feature_samples:
        type: integer
        minimum: 100
        default: 2000
        description: Surface samples (rays both ways along the normal) for the feature size.
      min_resolution:
        type: integer
        minimum: 100
        default: 2000
        description: Fewest octree leaves of the remesh, whatever the feature size (about 2 cm cells on a 7 cm part; coarser loses the shape before the projection can restore it).
      max_resolution:
        type: integer
        minimum: 1000
        default: 40000
        description: >
          Most octree leaves of the remesh. Time and memory grow with the leaves: measured on a 7x5x3 cm box,
          5,000 leaves 0.4 s, 20,000 2.4 s, 80,000 32 s (160,000 to 640,000 output faces); the projection
          takes the offset away at any resolution, so finer cells only resolve finer features.
      project:
        type: boolean
        default: true
        description: Project the remesh's vertices onto the input's surface (no shell offset remains); false gives the plain remesh, inflated by about one cell.
      project_max_cells:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: >
          Remesh vertices further than this many cells from the input are not projected: they span a hole
          (or fill a gap narrower than the cells) and are new surface, recorded as such; vertices within reach
          that the projection holds back short of the input at sharp edges are not, and stay in every check
          (record.remesh.vertices_held_back, held_back_distance_m). The shell lies within
          0.77 cells of a box's surface (measured), further around features thinner than a cell: at 1 cell,
          56% of Thingi10K 61460's remesh (0.6 mm features) stayed off its input, at 2 cells 6%; at 3 cells
          the caps over 10 mm holes of a test box were pulled onto their rims.
      project_relax_iterations:
        type: integer
        minimum: 0
        default: 10
        description: >
          Rounds in which each vertex the projection held back (its own closest point would fold a triangle:
          at sharp edges and a sheet's free edge) is offered instead the input's surface point closest to its
          neighbours' centroid, as far as no triangle folds; it slides along the surface onto the edge rather
          than staying up to a cell off it. 0 = no such rounds (held-back vertices stay where the
          projection left them: Thingi10K 771610's box then grows 0.84 mm at a sharp edge, 0.12 mm after 10).
      distance_samples:
        type: integer
        minimum: 100
        default: 4000
        description: Surface samples per mesh for the Chamfer and Hausdorff distances and for the offsets.
      max_hausdorff_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Reject when the symmetric Hausdorff distance (new surface left out of the result's samples) exceeds this fraction of the input's bounding-box diagonal.
      max_chamfer_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.005
        description: >
          Reject when the mean symmetric (Chamfer-L1) distance (new surface left out of the result's samples,
          as for Hausdorff) exceeds this fraction of the bounding-box diagonal (0.35 mm on a 7 cm part).
      max_offset_mm:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        description: >
          Reject when the result's surface lies further than this (mm, 95th percentile of the signed offsets
          of its samples, new surface left out) outside or inside the input. The 95th, not the maximum: a
          remesh's triangles cut sharp edges by up to a cell (Hausdorff bounds that), and the offset is the
          systematic shift of the surface. An offset on each side goes twice
          into a grasp's width: 0.2 mm a side is 0.4 mm of width, a tenth of the collide clearance (5 mm)
          and below a Panda pad's compliance; the old fixed remesh offset of 1.1-1.5 mm was 2-3 mm of width.
      max_bbox_growth_mm:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        description: >
          Reject when the bounding box grows by more than this (mm) in any of its six directions, unless the
          growth comes only from new surface (a cap over a hole) and the part on the input stays within it; the
          record then says why (bbox_growth_why). Same reason as max_offset_mm.
      max_area_ratio:
        type: number
        exclusiveMinimum: 1
        default: 1.5
        description: >
          Largest surface area of the remesh relative to the input. An open surface whose holes are
          wider than the octree cells comes back as a thin two-sided shell (ratio near 2); the remesh
          is then retried at 1/4 and 1/16 of the resolution, and the object rejected if it still is.
      max_volume_change:
        type: number
        exclusiveMinimum: 0
        default: 0.15
        description: >
          Reject when |V_out - V_in| / V_in exceeds this; checked only when the input encloses a
          volume (watertight), since an open mesh has none.
  decimate:
    type: object
    additionalProperties: false
    default: {}
    description: Quadric edge-collapse decimation (fast-simplification) of the repaired mesh.
    properties:
      reduction:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.6
        description: >
          The paper's decimation factor 0.6, read as the FRACTION OF FACES REMOVED (trimesh's and
          fast-simplification's target_reduction): the decimated mesh keeps about 40% of the faces.
      aggression:
        type: number
        minimum: 0
        maximum: 10
        default: 7
        description: fast-simplification's agg; higher collapses more per pass (faster, coarser).
      max_hausdorff_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Reject the decimated mesh when it is further than this (fraction of the diagonal) from the repaired one.
      distance_samples:
        type: integer
        minimum: 100
        default: 4000
        description: Surface samples per mesh for the distance check.
      on_failure:
        enum: [keep, reject]
        default: keep
        description: >
          When no step of the reduction back-off keeps the mesh closed and within max_hausdorff_rel
          (a 12-triangle box cannot lose 60% of its faces): keep passes the repaired mesh on
          undecimated (recorded as reduction_used 0), reject turns the object away.
  sample:
    type: object
    additionalProperties: false
    default: {}
    description: Antipodal sampling by ray cones (paper Section 3.2, Algorithm 1 step 1).
    properties:
      points:
        type: integer
        minimum: 1
        default: 1000
        description: >
          Surface points sampled per mesh (the repaired and the decimated mesh each). 1000 points x 3
          rays x 4 rotations x 2 meshes gives about 20,000 candidates per object, above the paper's
          average of 11,600 (391 M over 33,710 objects).
      rays_per_point:
        type: integer
        minimum: 1
        default: 3
        description: Rays cast from each point into the object, inside the cone around -n.
      cone_angle_deg:
        type: number
        exclusiveMinimum: 0
        maximum: 90
        default: 30
        description: >
          Vertex (full) angle of the ray cone; a ray leaves within half of it of -n, and a hit is
          antipodal when its normal is within half of it of -n of the origin.
      rotations:
        type: integer
        minimum: 1
        default: 4
        description: Approach directions per contact pair, evenly spaced about the contact line (4 = 90 degrees apart).
      min_width:
        type: number
        minimum: 0
        default: 0.002
        description: Drop contact pairs closer than this (m).
      surface_offset:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6
        description: Rays start this far inside the surface (m), so they do not hit their own triangle.
      meshes:
        type: array
        items: {enum: [repaired, decimated]}
        minItems: 1
        uniqueItems: true
        default: [repaired, decimated]
        description: Which meshes to sample on (the paper uses both).
  collide:
    type: object
    additionalProperties: false
    default: {}
    description: Gripper-vs-object collision filter (python-fcl), against the repaired mesh.
    properties:
      clearance:
        type: number
        minimum: 0
        default: 0.005
        description: >
          Each finger is opened this much further (m) than the grasp width, per side (never past the
          gripper's max_width), before checking. A pad is flat and square to the closing axis while
          the surface may lean up to half the cone angle: a 18.5 mm Panda pad tilted 15 degrees
          reaches about 3.4 mm past its centre, a 37.5 mm 2F-85 pad about 5 mm, so smaller
          clearances reject most grasps on flat faces.
  cluster:
    type: object
    additionalProperties: false
    default: {}
    description: Agglomerative clustering of collision-free grasps in SE(3) and choice of representatives.
    properties:
      n_clusters:
        type: object
        additionalProperties: {type: integer, minimum: 1}
        default: {franka_panda: 2000, robotiq_2f85: 5000}
        description: Clusters (= grasps to evaluate) per object, per gripper; the paper's 2000 and 5000.
      default_n_clusters:
        type: integer
        minimum: 1
        default: 2000
        description: For grippers not named in n_clusters.
      linkage:
        enum: [average, complete, single, weighted]
        default: average
        description: >
          Linkage. average (UPGMA) is the default: it works with any metric (the SE(3) distance is not
          Euclidean, so Ward's criterion does not apply), and unlike single linkage it does not chain
          neighbouring grasps into long clusters.
      symmetric:
        type: boolean
        default: true
        description: >
          Use min(d(g1, g2), d(g1, g2 Rz(pi))): a parallel-jaw gripper turned half a turn about its
          approach axis makes the same grasp. Default on, so two representatives are never spent on one grasp.
      translation_point:
        enum: [tcp, base]
        default: tcp
        description: >
          Where the translation in d is measured. tcp (the point between the pads) is what the grasp is
          about; the gripper base, ~0.1 m behind it, turns small rotations into large translations.
      rotation_scale:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: >
          Metres per radian: d = ||t1 - t2|| [m] + rotation_scale * arccos(|q1.q2|) [rad]. The paper
          adds metres and radians unscaled (rotation_scale: 1.0); on parts of a few cm that lets
          orientation swamp position, so the default weighs one radian like 5 cm.
      exact_max:
        type: integer
        minimum: 2
        default: 12000
        description: >
          Up to this many grasps the exact method runs (condensed distance matrix, n(n-1)/2 float64).
          Above it, a deterministic two-level scheme: seeded k-means in an embedding of the metric
          splits the grasps into blocks of at most exact_max, each block is clustered exactly into a
          share of the clusters proportional to its size (see graspfactory.grasps.cluster).
          20,000 grasps exactly need about 3.2 GB (scipy copies the matrix once).
  decompose:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Convex decomposition of the repaired mesh for the simulator: a single hull fills concavities
      and gives wrong labels, and SAPIEN's CPU backend does not use triangle meshes for contacts with
      dynamic bodies. A part whose convex hull is already within the surface bound gets that hull
      (convex_first); every other part goes through CoACD (Wei et al. 2022, seeded, in-process). The
      union of the parts is measured against the repaired mesh and recorded (record.surface, mm).
    properties:
      convex_first: {type: boolean, default: true, description: "first pass: a part whose convex hull lies within the surface bound everywhere (Hausdorff) is its own one part, with no search"}
      threshold: {type: number, exclusiveMinimum: 0, default: 0.05, description: "CoACD concavity threshold, a fraction of the diagonal (smaller = more parts)"}
      max_convex_hull: {type: integer, default: 32, description: "cap on parts (-1 = none); CoACD's parts are merged down to it, except where every merge left would give a hull of more than max_ch_vertex vertices (merge volume): then more parts remain"}
      merge: {enum: ["coacd", "volume", "none"], default: "volume", description: "how CoACD's parts are merged down to max_convex_hull. coacd: CoACD's own pass (its concavity metric for every pair; 75 of 100 s of CoACD on the top plate, measured); volume: greedy, the pair whose merged hull adds the least volume first (graspfactory.physics.decompose.merge_hulls), also below the cap while a merge adds under merge_added_volume_rel; none: every part CoACD cut"}
      merge_added_volume_rel: {type: number, minimum: 0, default: 0.001, description: "merge volume: below the cap, parts are still merged while the merged hull adds less than this fraction of the mesh's volume (0.1%: nothing a finger can feel, and fewer shapes for the simulator)"}
      merge_forced_max_added_rel: {type: number, minimum: 0, default: 0.01, description: "merge volume: above max_convex_hull, a merge is still skipped when it would add more than this fraction of the mesh's volume. With the vertex cap (max_ch_vertex) the cheap merges can all be barred and the next ones bridge concavities: the elbow joint's parts went to 49 with one merge adding 54% of its volume, its union 1.7 mm off the mesh; with 1%, 61 parts and 0.46 mm (bench/bench_decompose.py). Without the cap its forced merges added at most 1.1%"}
      preprocess_mode: {enum: ["auto", "on", "off"], default: "off", description: "CoACD's manifold preprocessing (a voxel remesh at preprocess_resolution). Off: repair hands over a closed manifold already, and the voxel remesh moves the surface"}
      preprocess_resolution: {type: integer, minimum: 1, default: 50, description: "CoACD's voxel resolution for its preprocessing (used only when preprocess_mode is not off; CoACD's default)"}
      resolution: {type: integer, minimum: 100, default: 500, description: "CoACD sampling resolution of its concavity metric (was 1000; with the tree search below, the default top plate's cut phase took 5 CPU-s instead of 27, and its union's mean surface distance went from 0.48 to 0.18 mm, bench/bench_decompose.py)"}
      mcts_iterations: {type: integer, minimum: 1, default: 10, description: "CoACD tree-search iterations per cut (was 40; see resolution)"}
      mcts_nodes: {type: integer, minimum: 1, default: 5, description: "CoACD tree-search child nodes per level (was 10)"}
      mcts_max_depth: {type: integer, minimum: 1, default: 1, description: "CoACD tree-search depth (was 2). A shallower search cuts less well and leaves more parts to merge, which the volume merge does cheaply"}
      max_ch_vertex: {type: integer, minimum: 8, default: 64, description: "vertices per hull at most (or PhysX's 255, whichever is smaller), for CoACD's hulls and the merged ones alike (a merge that would give more is skipped); the convex first pass keeps the whole hull up to 255"}
      distance_samples: {type: integer, minimum: 100, default: 4000, description: "surface samples per mesh (each way) for the union's surface distance and the convex_first test"}
      max_surface_mm: {type: number, exclusiveMinimum: 0, default: 1.0, description: "bound on the union's surface distance (mm; with max_surface_rel, whichever is smaller), recorded as surface_within_bound: the simulator grasps the union, so its distance to the mesh goes into every contact, up to twice into a width; 1 mm is a fifth of the collide clearance (5 mm)"}
      max_surface_rel: {type: number, exclusiveMinimum: 0, default: 0.01, description: "the same bound as a fraction of the diagonal, for small parts (0.5 mm on a 5 cm bearing)"}
      surface_statistic: {enum: ["chamfer_mm", "p95_mm", "p99_mm", "hausdorff_mm"], default: "chamfer_mm", description: "which figure of record.surface the bound applies to (record.surface_within_bound); every figure is recorded. The mean (chamfer_mm): a convex decomposition bridges narrow concavities by design, so the maximum is a few mm on the default parts whatever the settings (2.5 and 4.3 mm on the hanger and the bearing with the settings before this one)"}
  split:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Train / val / test by object. Each object draws u in [0, 1) from its own seed (seed, object
      id, stage "split") and the fractions cut [0, 1); an object's split never changes when others
      are added. The defaults are the paper's 12,903 / 1,434 / 353 objects (Section 3.5).
    properties:
      fractions:
        type: object
        additionalProperties: false
        required: [train, val, test]
        default: {train: 0.8783525, val: 0.0976174, test: 0.0240301}
        properties:
          train: {type: number, minimum: 0, maximum: 1}
          val: {type: number, minimum: 0, maximum: 1}
          test: {type: number, minimum: 0, maximum: 1}
  dataset:
    type: object
    additionalProperties: false
    default: {}
    description: The merged store per gripper (results/dataset/<gripper>.zarr).
    properties:
      collision_negatives:
        type: boolean
        default: true
        description: >
          Keep the candidates that collide with the object (negatives/*, with the colliding gripper
          parts), apart from the physics failures. They are about 3/4 of the candidates.
  stats:
    type: object
    additionalProperties: false
    default: {}
    description: Statistics and plots of each merged dataset (results/dataset/stats/<gripper>/).
    properties:
      coverage_objects:
        type: integer
        minimum: 1
        default: 4
        description: Objects drawn (seeded) for the grasp-coverage plot, as the paper's four.
      overlay:
        type: object
        default: {}
        additionalProperties: {type: string}
        description: >
          Other datasets' mesh metrics to overlay on the density curves: name -> TSV with columns
          triangles, vertices, edge_length_mean, edge_length_std (metres), as written by
          `graspfactory mesh-metrics` (e.g. from ACRONYM's files).
  evaluate:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Physics evaluation, by the protocol of graspfactory.physics.protocol, in the engine
      ``engine`` names (graspfactory.physics.engines). The labels depend on every key here, and
      all of them are stored with the labels.
    properties:
      engine:
        enum: [sapien, mujoco, mjx]
        default: sapien
        description: >
          The physics engine. sapien: SAPIEN 3 (PhysX 5, CPU), one fresh scene per trial, trials
          spread over processes (the labels' reference: every figure in the README before the
          engines section is SAPIEN's). mujoco: MuJoCo's C engine on the CPU, one model per object
          and gripper and every trial of every grasp one world of one batch, stepped on threads.
          mjx: MuJoCo XLA on JAX, the same model and batch, on a GPU where JAX sees one (the
          evaluate rule then asks for a GPU) and on JAX's CPU backend otherwise. The protocol,
          the contact model's physical settings and the stores are the same for all three; the
          engines' numerical settings are their own (SAPIEN's below, mujoco's and mjx's under
          mujoco).
      mujoco:
        type: object
        additionalProperties: false
        default: {}
        description: >
          Numerical settings of the MuJoCo model (engines mujoco and mjx), held to a reference
          at half the step and twice the iterations (README, Engines). The physical settings
          (friction, mass, grip force, drive gains, protocol) are the ones above.
        properties:
          dt: {type: number, exclusiveMinimum: 0, default: 0.004166666666666667, description: "Numerical: s, the time step: 1/240, SAPIEN's step here, so that both engines' checks fall at the same times"}
          check_every: {type: integer, minimum: 1, default: 8, description: "Numerical: steps per contact check (33 ms at 1/240 s, as SAPIEN's check_every). The batch runs in chunks of this many steps"}
          solver: {enum: [Newton, CG], default: Newton, description: "Numerical: MuJoCo's constraint solver. Newton: MuJoCo's default, which its modelling guide calls 'the best choice for most models' and recommends against slip (with elliptic cones and a large impratio)"}
          iterations: {type: integer, minimum: 1, default: 50, description: "Numerical: the solver's iterations at most (MuJoCo's default 100). Newton 'usually [converges in] around 5, and rarely more than 20' (MuJoCo modelling guide); measured against 100 in the reference"}
          ls_iterations: {type: integer, minimum: 1, default: 20, description: "Numerical: line-search iterations at most per solver iteration (MuJoCo's default 50)"}
          cone: {enum: [elliptic, pyramidal], default: elliptic, description: "Friction cone. Elliptic: isotropic Coulomb friction, as PhysX's; MuJoCo's modelling guide recommends it 'when grasp stability ... matters' (its default is pyramidal)"}
          impratio: {type: number, exclusiveMinimum: 0, default: 10.0, description: "Ratio of frictional to normal constraint impedance: MuJoCo's modelling guide gives 10 for manipulation, to stiffen the tangential resistance (MuJoCo's soft friction lets a held part creep) without raising the friction coefficient. Between numerical and physical: it sets how fast a part that friction should hold still creeps"}
          solref_timeconst: {type: number, exclusiveMinimum: 0, default: 0.01, description: "Numerical: s, the contacts' and equalities' constraint time constant (MuJoCo's default 0.02; its modelling guide gives 0.004-0.01 for crisper rigid contacts, and MuJoCo needs at least two time steps, 8.3 ms at 1/240 s). See solimp for the measured penetration"}
          solimp:
            type: array
            items: {type: number}
            minItems: 3
            maxItems: 3
            default: [0.97, 0.995, 0.001]
            description: >
              Physical target, numerical means: the contacts' impedance (dmin, dmax, width in m;
              MuJoCo's default 0.9, 0.95, 0.001). The parts are rigid metal and the pads rigid at this
              scale, so a pad pressing with the full grip force should sink into a part by less than
              penetration_tolerance (1 mm). MuJoCo's softness is mass-normalised, so the lightest part
              sinks deepest: the default set's lightest, the kingpin nut, is 15.7 g. Measured on a 10 mm
              box gripped across its faces (per pad, Panda / 2F-85): at MuJoCo's default 5.6 / 5.0 mm
              for 5 g, 0.9 / 2.6 mm for 50 g; at 0.95, 0.99: 0.8 / 1.8 mm for 14 g; at 0.97, 0.995:
              0.64 / 0.89 mm for 15.7 g (1.14 mm on the 2F-85 for 11 g); at 0.99, 0.999: 0.43 / 0.63 mm
              for 14 g. The least stiff of these that meets the target is taken: the stiffest one made
              the labels depend more on the step (the Panda's nominal labels on five objects agreed
              with the half-step reference on 97.0% at 0.99, 0.999, against 99.0% at 0.95, 0.99;
              99.4% over all objects and both grippers at the chosen setting). Lighter parts need a
              stiffer setting (or a smaller step)
          multiccd: {type: boolean, default: true, description: "Numerical: several contact points per convex pair (MuJoCo 4's default). Without it a flat pad on a flat face touches at one point, which resists no torque: measured, the trials then agreed with SAPIEN's on 37% of 60 bearing trials, against 98% with it"}
          hand_armature: {type: number, minimum: 0, default: 2.0, description: "Numerical, stated reason: reflected inertia (kg; kg m^2 for the turns) on each virtual hand joint. MuJoCo integrates a position actuator's stiffness explicitly (implicitfast is implicit in velocity only), which is stable while hand_stiffness x dt^2 / inertia < 4: the palm's own 0.01 kg m^2 about the pivot gives about 170, and the hand shook its parts loose in every turn. At 2, 0.87: stable; the hand still trails its targets by hand_damping / hand_stiffness (20 ms), as in SAPIEN, whose drives are implicit"}
      mjx:
        type: object
        additionalProperties: false
        default: {}
        description: "Engine mjx only (it uses the mujoco settings for the model)"
        properties:
          impl: {enum: [jax, warp], default: jax, description: "MJX's implementation: jax (XLA, any JAX backend) or warp (MuJoCo Warp, where warp-lang is installed; NVIDIA GPUs only)"}
          device: {type: [string, "null"], default: null, description: "JAX device to run on (e.g. gpu, cpu); null: JAX's default (a GPU where there is one)"}
          compile_cache: {type: [string, "null"], default: results/cache/jax, description: "JAX's persistent compilation cache (a directory, relative to the run's working directory; on a cluster, on the shared file system), so that the evaluate jobs of a run compile each shape class once and load it after (engines/mjx.py: a fresh job then spends about 12 s loading instead of about 73 s compiling, measured on the strut); null: none, unless JAX_COMPILATION_CACHE_DIR is set"}
      max_grasps:
        type: object
        additionalProperties: {type: integer, minimum: 0}
        default: {franka_panda: 60, robotiq_2f85: 60}
        description: >
          Representatives evaluated per object and gripper (a seeded random subset when there are
          more), each in robust.trials trials. The default (60 x 5 trials) lets the whole default
          run finish in under 20 minutes on 2 cores; config.paper.yaml has the paper's 2000 and 5000.
      default_max_grasps: {type: integer, minimum: 0, default: 60, description: "for grippers not named in max_grasps (as max_grasps' default)"}
      mass: {type: [number, "null"], exclusiveMinimum: 0, default: null, description: "kg: one uniform mass for every object (the paper's choice; it gives no value, so none is assumed here), or null: each object's own, its material's density times its repaired volume"}
      material:
        enum: [steel, aluminium, abs, pla]
        default: steel
        description: >
          The objects' material when mass is null, for its density (kg/m^3): steel 7850 (EN
          1993-1-1, Eurocode 3, 3.2.6: rho = 7850 kg/m^3), aluminium 2700 (EN 1999-1-1, Eurocode
          9, 3.2.5), ABS 1050 and PLA 1260 (Stratasys' FDM material data: specific gravity 1.05
          and 1.264, ASTM D792). Steel by default: the default objects are machine parts (axles,
          bolts, nuts, bearings, plates).
      density: {type: [number, "null"], exclusiveMinimum: 0, default: null, description: "kg/m^3: overrides the material's density when mass is null"}
      friction: {type: number, minimum: 0, default: 0.5, description: "static = dynamic Coulomb coefficient of object and pads (PhysX combines the two materials' by averaging; both are this). 0.5: the mean Dex-Net's robust grasp metrics assume (Mahler et al. 2016, 2017: mu ~ N(0.5, 0.1)) and Isaac Lab's default rigid-body material (0.5 static and dynamic); robust.friction_sigma_rel spreads it"}
      gravity: {type: number, minimum: 0, default: 9.81, description: "m/s^2 along -z. Physical, from a standard: standard gravity g_n = 9.80665 m/s^2 (3rd CGPM, 1901), rounded (0.03% more); local gravity on Earth ranges from about 9.78 (equator) to 9.83 (poles), 0.3% either way"}
      dt: {type: number, exclusiveMinimum: 0, default: 0.004166666666666667, description: "Numerical: the time step (s), 1/240. Measured (README, Agreement with high-accuracy runs): the derived reference (half the step, twice the iterations, all else shared) agrees on 99.4% of the default objects' 156 grasps per gripper, and 1/200 or 1/180 (2F-85, no armature) fell to 94.9-98.7% against a 1/480 s, 100/8 reference. 1/240 is PyBullet's default step; SAPIEN 3's is 0.01 s"}
      solver: {enum: [TGS, PGS], default: TGS, description: "Numerical: PhysX's solver. TGS: SAPIEN 3's default and the one Isaac Lab recommends for articulated robots; PhysX's documentation (PxSolverType) says TGS 'can lead to improved convergence and handle large mass ratios, long chains and jointed systems better' (each hand is an articulation with tendons, its 0.73-0.93 kg palm on 10 g virtual links). PGS is not measured here"}
      pcm:
        type: object
        additionalProperties: {type: boolean}
        default: {franka_panda: false, robotiq_2f85: true}
        description: >
          Per gripper: PhysX persistent contact manifolds (PhysX's own default) or, off, contacts
          made afresh each step. For the Panda, PCM made box-against-thin-hull contacts flip their
          normal and report a centimetre of penetration at once (read as unstable), squeezed parts
          out while closing, or tripled the grip force; each of the Panda's disagreements with its
          high-accuracy reference went back to that, and all go away without PCM. The 2F-85 agrees
          with its reference less often without PCM (92% against 99%), so it keeps it.
      default_pcm: {type: boolean, default: true, description: "for grippers not named in pcm"}
      position_iterations:
        type: [integer, object]
        minimum: 1
        additionalProperties: {type: integer, minimum: 1}
        default: {franka_panda: 40, robotiq_2f85: 15}
        description: >
          Numerical: PhysX position iterations per step (the object and the hand; PhysX solves a
          contact at the larger of its two bodies' counts), one number for every gripper or one
          per gripper (others: default_position_iterations). Measured on the check that has one
          right answer, a box held across its faces with its centre of mass on the closing axis
          (nothing turns it or pulls it through the pads: tests/unit/test_physics.py), and on the
          analytic grid (bench_analytic.py): at 15 the Panda's solve has not converged. Of 144
          held boxes (three sizes, two widths, centred and 5 mm off, friction 0.4-1.0, 0.05-0.8
          kg), 70 turn more than 5 degrees with no torque on them (up to 127) and the grasp point
          creeps up to 26 mm, at every friction; the analytic grid's long box is held still in
          51% of the cases physics says, and the linear grid's held parts turn a median 0.26 rad.
          On the 0.2 kg boxes at friction 0.5: at 20 the turn stops but the grip force reads
          0.69-1.31 of the drives' limit; at 30, 4 of 12 still turn 5-13 degrees; from 40 on (40,
          45, 50, 80, 100) none turns more than 5 degrees. At 40 none of the 144 turns more than
          3.0 degrees or creeps more than 2.8 mm (the 50 g boxes' force reading scatters,
          0.72-1.48 of the limit; 0.9-1.06 for the others), and the grid holds the long box still
          in 92.7% of its cases (73% at 50, 90% at 80: near its 0.05 rad threshold the count still
          moves single cases), its clear linear cases agreeing on 99.4% (97.5% at 15). The Panda
          takes 40, the smallest count at which the held boxes stop turning (about 1.8 times the
          CPU time of 15 per simulation: 0.15 s against 0.08 on these boxes). The 2F-85 (its contacts with persistent manifolds, pcm) has converged at
          15: its boxes stay within 0.1 mm and 0.1 degrees, and the grid agrees on 100% (held still
          100%); more iterations only scatter its force reading (0.75-1.61 of the limit at 40), so
          it keeps 15
      default_position_iterations: {type: integer, minimum: 1, default: 15, description: "for grippers not named in position_iterations, and for scenes without a hand"}
      velocity_iterations: {type: integer, minimum: 0, default: 2, description: "Numerical: PhysX velocity iterations per step (objects and hands; PhysX's and SAPIEN 3's default is 1). Measured (README, What limits the speed; commit 5dc302f): 15/2 agrees on 99.4-100% with the derived reference (30/4 at half the step) and a 100/8 reference at 1/480 s, while 10/1 fell to 83-97% (Panda, earlier versions)"}
      patch_radius: {type: number, minimum: 0, default: 0.0, description: "PhysX torsional patch radius (m) of the finger and part shapes: torsional friction from the contact's compression, growing with its depth. 0 (PhysX's default): none beyond what the spread of the contact points gives. PhysX's documentation says it acts only on friction patches with a single anchor; at 10 mm it changed one of 45 turns in bench/bench_analytic.py's rotation grid without PCM (--config). PhysX 5's TGS contact setup takes the torsional radius of a patch as max(min_patch_radius, sqrt(penetration x patch_radius)): Hertz's a = sqrt(R d) with R = patch_radius and d the solver's penetration, which is a numerical depth (contact offset, iterations, step), not the pads' compression; so this is a numerical setting here, and min_patch_radius, a declared radius, is the physical one. No source sizes either yet for these pads"}
      min_patch_radius: {type: number, minimum: 0, default: 0.0, description: "PhysX minimum torsional patch radius (m): torsional friction on every contact, however shallow. 0 (PhysX's default): none. See patch_radius"}
      contact_offset: {type: number, exclusiveMinimum: 0, default: 0.001, description: "Numerical: PhysX contact offset (m) of every shape (SAPIEN 3's default 10 mm): two shapes get contacts once they are within the sum of their offsets, touching or not, and the solver pays for each such contact point. At 2 mm, half of the contacts on finely decomposed parts carried no force (up to 23 pairs per finger on the bearing); 1 mm is still above the largest relative motion per step (the fingers close at up to 0.2 m/s, 0.83 mm a step: measured peaks 145 mm/s Panda, 199 mm/s 2F-85 pad, at the widest grasps)"}
      max_depenetration_velocity: {type: number, exclusiveMinimum: 0, default: 2.0, description: "Numerical: m/s at most at which PhysX pushes overlapping bodies apart (object and hand links). PhysX's default is unbounded: a finger that sinks into a part is then pushed out at once, which can eject the part or blow the step up (read as unstable), and which changes with the time step (commit 5355487). 2 m/s is a stated choice: six times the protocol's 0.31 m/s peak hand speed, and 8.3 mm a step at 1/240 s, more than the 1 mm an overlap may start with"}
      open_clearance: {type: number, minimum: 0, default: 0.005, description: "Protocol: each finger starts this far outside the grasp width (m; never past max_width, so Panda grasps wider than 70 mm start with less), as collide checked. Stated reason: the default of collide.clearance, sized there from the pad tilt (a flat pad on a surface leaning 15 degrees reaches 3.4 mm (Panda) to 5 mm (2F-85) past its centre); the real hands open to a commanded width, which no source ties to a grasp"}
      finger_stiffness: {type: number, exclusiveMinimum: 0, default: 10000.0, description: "Drive model, stated reason: finger position drive (N/m; four-bar: scaled by the bar length squared, 32.6 N m/rad at the 2F-85's 57.1 mm bar). The targets end 10 mm (Panda) or 0.2 rad (2F-85) past the closed limit, beyond the 7 mm (70 N / 1e4 N/m) and at most 0.175 rad at which the drive reaches its force limit, so a finger stopped by a part always pushes with closing_force, as the real hands grip under force control (libfranka's grasp(width, speed, force); the 2F-85's FORCE register sets its motor current). The value only sets how the fingers follow their ramp (1.25 mm behind it at 125 mm/s); no source gives the real drives' impedance"}
      finger_damping: {type: number, minimum: 0, default: 100.0, description: "Drive model, stated reason: N s/m (four-bar: scaled as finger_stiffness). With the 1 kg finger_armature a Panda finger's drive is a 15.8 Hz oscillator at a damping ratio of 0.50 (4.1 without the armature); a 2F-85 driver, whose pad joint carries the armature too, about 11 Hz at 0.35. At its force limit a finger could still move at 70 N / 100 N s/m = 0.7 m/s, far above the closing ramp, so damping does not slow closing"}
      finger_armature: {type: number, minimum: 0, default: 1.0, description: "reflected drive inertia on each finger joint (kg; four-bar: kg m^2 per m^2 of bar length squared). The real fingers are driven through a gearbox, so their effective mass is far above the links'. Without it the 2F-85's drivers chattered at +-10 rad/s about a still position (its tendon-coupled links weigh 20-30 g) and squeezed some parts with 1-5 kN for a 100 N grip; with 1.0 the chatter and the spikes are gone (mean grip force at most 343 N in its high-accuracy reference, against 5.2 kN)"}
      hand_stiffness: {type: number, exclusiveMinimum: 0, default: 100000.0, description: "Drive model, stated reason: the virtual hand joints' position drive (N/m on x, y, z; N m/rad on yaw, roll, pitch). Stiff enough that a held 1.2 kg part sags the hand by 0.12 mm; with hand_damping the hand follows its schedule 20 ms late (c/k) without overshoot. Not a real arm's impedance: the protocol moves a free hand (the paper moved a whole Panda robot, and gives no drive settings)"}
      hand_damping: {type: number, minimum: 0, default: 2000.0, description: "Drive model, stated reason: N s/m (N m s/rad): over-damped (damping ratio 3.0-3.5 on z for the hands alone, 2.2 with a 1.2 kg part), time constant c/k = 20 ms. Measured (a 50 mm box, both grippers, 0.2 and 1.2 kg): the hand trails its scheduled target by up to 5.7 mm at the lifts' 0.31 m/s peak and by 5-8.5 degrees in the turns, so the perturbations are the schedule smoothed by about 20 ms"}
      close_time: {type: number, exclusiveMinimum: 0, default: 0.4, description: "Protocol, stated reason: s to ramp the finger targets from open to past closed (object gravity off); closing ends sooner once the grip is set (grip_hold; measured on boxes 10-75 mm wide: after 0.17-0.37 s). The ramp moves a Panda finger at 37.5-125 mm/s (grasp width 0-70 mm; measured peaks 58-145 mm/s, the drive overshooting the ramp's start), up to 2.9 times the Franka hand's 50 mm/s per finger (secondary sources), and a 2F-85 pad at measured peaks of 74-199 mm/s (up to 164 mm/s along the closing axis) against Robotiq's 20-150 mm/s (manual, secondary; per finger or gap, not said). The real fingers cross the 5 mm clearance in 0.1 s (Panda) or 0.03-0.07 s (2F-85), well within 0.4 s; the ramp's speed sets how hard the fingers meet the part"}
      grip_hold: {type: [number, "null"], minimum: 0, default: 0.05, description: "s both pads must touch with every finger drive at its force limit before closing ends (the grip is set; the rest of the ramp would change nothing). null: the ramp always runs the whole close_time (labels stored before this setting were made so). Stated reason: as contact_grace (three checks, 67 ms at check_every 8); measured (README, What limits the speed): 1.2x faster, 100% (Panda) / 98.1% (2F-85) agreement with the 100/8 reference, and the independent references, which run the whole ramp, agree on 96.8-100%"}
      settle_time: {type: number, minimum: 0, default: 0.2, description: "Protocol, stated reason: s with gravity on before the perturbations (the paper gives none): ten of the hand drives' 20 ms time constants, while a part the grip cannot carry falls 0.20 m in 0.2 s (past max_slip after 0.10 s) and fails before any perturbation"}
      max_slip: {type: number, exclusiveMinimum: 0, default: 0.05, description: "Protocol, stated reason: m the grasp point (the object point at the TCP when the hand closed) may move relative to the palm between closing and the end and still succeed (more: failure 'slipped'). 5 cm is more than either pad is long (18.5 mm Panda, 37.5 mm 2F-85): the point that was held has left the pads; it is half the paper's 100 mm real-robot lift. Measured: no ACRONYM grasp slides 5 cm (README, Known limits of the labels)"}
      check_every: {type: integer, minimum: 1, default: 8, description: "Numerical: contacts are checked every this many steps: 8 = 33 ms at 1/240 s, under contact_grace and grip_hold (50 ms: a gap is called at the third contactless check, 67 ms). Measured (README, Agreement with high-accuracy runs): the independent references, which check every step (and halve the step and the contact offset), agree with these labels on 96.8-100%"}
      contact_grace: {type: number, minimum: 0, default: 0.05, description: "Protocol, stated reason: s without contact on both fingers before contact_throughout counts the grasp lost, and before closing ends in no_contact (shorter gaps are solver flicker). A part that has let go falls 12 mm in 0.05 s (22 mm by the third check, 67 ms), far beyond the 1 mm contact offset, so a real loss does not come back; the paper counts contact 'during the entire simulation' and states no tolerance"}
      max_speed: {type: number, exclusiveMinimum: 0, default: 20.0, description: "Numerical bound, stated reason: object speed (m/s) above which the simulation is unstable. The protocol's moves peak at 0.31 m/s (lifts) and 4.9-8.2 rad/s (turns: 1.6 m/s at 0.2 m from the pivot; measured 0.33 m/s at a held box's centre), so 20 m/s is an order of magnitude beyond any motion the hand gives. It is close to a fall, though: a part dropped as the 2F-85's settle begins would reach 17.7 m/s by the end of its protocol (between_at_end stops such runs early, physics/protocol.py point 6)"}
      max_penetration: {type: number, exclusiveMinimum: 0, default: 0.01, description: "Numerical bound, stated reason: penetration (m) after the first step beyond which the simulation is unstable (a start inside the part is initial_collision at any depth). 10 mm is more than either pad is thick (6 mm Panda, 7 mm 2F-85) and ten contact offsets: a finger that deep has passed through its pad, which no grip force does to a rigid part; the Panda's PCM normal flips reported a centimetre at once (see pcm)"}
      penetration_tolerance: {type: number, exclusiveMinimum: 0, default: 0.001, description: "Numerical, stated reason: overlap (m) at the first step that counts as an initial collision, however deep (checked before the instability bounds). 1 mm is the contact offset and the bound decompose records on how far its convex parts lie from the mesh collide checked (max_surface_mm), a fifth of the 5 mm opening clearance: a shallower overlap can come from the convex parts rather than the grasp"}
      workers: {type: integer, minimum: 0, default: 0, description: "worker processes (0 = the job's threads)"}
      record_per_reason: {type: integer, minimum: 0, default: 2, description: "Not physics, stated reason: grasps recorded per outcome (successes, and each failure reason). Each recorded grasp is re-simulated with its states and must repeat its label (a determinism check); at 2 a job re-simulates at most 12 grasps (6 outcomes), under 4% of the default job's 60 x 5 trials"}
      robust:
        type: object
        additionalProperties: false
        default: {}
        description: >
          The robust label (graspfactory.physics.robust): each evaluated grasp runs ``trials``
          seeded trials, trial 0 at the nominal settings, the others with what a real robot does
          not know exactly drawn anew (each draw a normal clipped at 3 sigma); success =
          success_probability >= threshold. Each trial's settings and outcome are stored.
        properties:
          trials: {type: integer, minimum: 1, default: 5, description: "K, trials per grasp (1: the nominal trial alone, the label before this setting)"}
          threshold: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "success = the fraction of successful trials is at least this"}
          friction_sigma_rel: {type: number, minimum: 0, maximum: 0.33, default: 0.2, description: "friction coefficient's standard deviation, relative to the nominal"}
          mass_sigma_rel: {type: number, minimum: 0, maximum: 0.33, default: 0.1, description: "object mass's standard deviation, relative"}
          force_sigma_rel: {type: number, minimum: 0, maximum: 0.33, default: 0.1, description: "grip force's standard deviation, relative to the gripper's closing_force"}
          translation_sigma: {type: number, minimum: 0, default: 0.002, description: "m, the hand's position error relative to the object, per axis of the gripper frame"}
          rotation_sigma_deg: {type: number, minimum: 0, default: 2.0, description: "degrees, the hand's orientation error about the TCP, per axis of the gripper frame"}
      protocols:
        type: object
        default:
          franka_panda:
            success: contact_throughout
            phases:
              - {name: lift, duration: 0.5, move: {z: 0.10}}
              - {name: rotate, duration: 0.5, move: {roll: 1.5707963}}
              - {name: lower, duration: 0.4, move: {z: -0.05, roll: -1.5707963}}
              - {name: shake, duration: 0.6, shake: {axis: z, amplitude: 0.015, frequency: 2.5}}
          robotiq_2f85:
            success: between_at_end
            phases:
              - {name: up, duration: 0.5, move: {z: 0.10}}
              - {name: down, duration: 0.5, move: {z: -0.10}}
              - {name: rotate, duration: 0.6, move: {yaw: 3.1415927}}
        description: >
          Protocol, per gripper: the success criterion (contact_throughout: both fingers keep contact
          to the end; between_at_end: the object is between the pads at the end) and the phases, each
          a smooth move of the virtual hand joints (x, y, z in m; yaw, roll, pitch in rad about the
          world axes through the start TCP; profile 0.5 - 0.5 cos(pi t/T), peaking at pi/2 times the
          mean rate) or a shake (sinusoid on one axis). Source for the kinds of motion, not their
          sizes (paper, Section 3.3): the Panda moves 'through a set of pre-defined poses' and keeps
          contact 'during the entire simulation'; the 2F-85 moves 'along the positive and negative
          world z-axis' and rotates 'about the world z-axis', and succeeds 'if the object remains in
          between the fingers'. The 0.10 m lifts are the height of the paper's real-robot trials (it
          'picks up the object 100 mm off the table'); the rest are stated choices: the Panda turns
          the grasp 90 degrees about the closing axis (world x: gravity then pulls along the pads'
          width, not out of the hand), lowers 0.05 m turning back, and shakes 15 mm at 2.5 Hz (peak
          0.24 m/s and 3.7 m/s^2; 30 mm at 5 Hz moved ACRONYM success rates by under a point, README);
          the 2F-85 makes a half turn. Durations keep the lifts' peaks at 0.31 m/s and 2.0 m/s^2 (a
          fifth of g) and the turns at 4.9-6.2 rad/s (Panda; 31-48 rad/s^2) and 8.2 rad/s (2F-85,
          43 rad/s^2); the hand trails them by about 20 ms (hand_damping).
        additionalProperties:
          type: object
          required: [success, phases]
          properties:
            success: {enum: [contact_throughout, between_at_end]}
            phases:
              type: array
              items:
                type: object
                required: [name, duration]
                properties:
                  name: {type: string}
                  duration: {type: number, exclusiveMinimum: 0}
                  move: {type: object, additionalProperties: {type: number}, propertyNames: {enum: [x, y, z, yaw, roll, pitch]}}
                  shake:
                    type: object
                    required: [axis, amplitude, frequency]
                    properties:
                      axis: {enum: [x, y, z, yaw, roll, pitch]}
                      amplitude: {type: number}
                      frequency: {type: number, exclusiveMinimum: 0}
