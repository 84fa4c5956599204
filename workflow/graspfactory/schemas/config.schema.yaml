$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  graspfactory configuration. Science only: what is computed, never where or how fast. Every key
  has a default, filled in by validation (snakemake.utils.validate, or graspfactory.config.load_config).
  Every setting states its unit in x-unit (the unit its value is written in: metres, seconds,
  kilograms unless the key's name says mm or deg) and the source of its default in x-source (a cited
  source, a measurement, a stated estimate or choice with its reason); docs/configuration.md is
  generated from them (bench/_config_page.py). JSON Schema validators ignore x- keywords.
type: object
additionalProperties: false
properties:
  seed:
    type: integer
    minimum: 0
    default: 0
    x-unit: "-"
    x-source: "software: any value will do; 0 by convention. Every result depends on it, so a run states it"
    description: >
      Root seed. Each job's generator is SeedSequence([seed, hash(object_id), stage, ...]), so a
      result never depends on job order, --cores or which other objects are in the run.
  manifest:
    type: string
    default: data/objects/manifest.tsv
    x-unit: "- (path)"
    x-source: "software: the embedded default objects shipped with the repository (data/objects/)"
    description: >
      Object manifest (TSV: object_id, path, sha256, units, source, license); paths relative to
      the manifest's folder. `graspfactory manifest DIR --units mm` writes one for a folder.
  grippers:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    default: [franka_panda, robotiq_2f85]
    x-unit: "- (names)"
    x-source: "the paper's two grippers, the Franka Panda hand and the Robotiq 2F-85 (GraspFactory, Section 3.3); both are built in (data/grippers/)"
    description: Gripper folders under gripper_dir to generate grasps for.
  gripper_dir:
    type: string
    default: data/grippers
    x-unit: "- (path)"
    x-source: "software: the built-in grippers' folder in the repository"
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
      relative and absolute terms; the record says which step was taken and every figure. An
      accepted result whose bodies overlap is then made one solid, their union (record.bodies_united).
    properties:
      skip_if_watertight:
        type: boolean
        default: true
        x-unit: "-"
        x-source: "software: least change first; a mesh the later stages can use as it is needs no repair"
        description: Keep a mesh that is already watertight, manifold and consistently wound as it is (the checks still run).
      light_fix:
        type: boolean
        default: true
        x-unit: "-"
        x-source: "software: least change first; fixes that move no surface come before a remesh, which moves all of it"
        description: Try the light fixes (step 2) before the remesh; false goes from kept straight to the remesh.
      merge_tolerance_rel:
        type: number
        minimum: 0
        default: 1.0e-6
        x-unit: "fraction of the diagonal"
        x-source: >
          stated estimate: STL stores float32 coordinates (7 significant digits) and exporters commonly
          write 6, so copies of one vertex differ by up to about 1e-6 of the part's size; real features
          are orders of magnitude larger
        description: >
          Light fix: vertices closer than this fraction of the bounding-box diagonal are merged (0.1 um on
          a 10 cm part).
      light_tolerance_rel:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
        x-unit: "fraction of the diagonal"
        x-source: >
          stated estimate: 10 um on a 10 cm part, far below what a grasp can feel and far above MeshFix's
          own rounding of the vertices (under 1e-6 m, measured)
        description: >
          The light fixes must keep the input's surface on the result: an input sample is on it when within
          this fraction of the diagonal; a sample further than this counts as moved or removed
          (light_max_removed_fraction bounds their share).
      light_max_removed_fraction:
        type: number
        minimum: 0
        maximum: 1
        default: 0.01
        x-unit: "fraction of the surface samples"
        x-source: >
          stated estimate: MeshFix's cleaning drops the faces around self-intersections and small stray
          components (scan debris inside a YCB can); more than 1% of the surface gone is a change of
          shape, left to the remesh
        description: >
          The light fixes are accepted while at most this fraction of the input's surface samples lies off
          the result (further than light_tolerance_rel). Samples on a dropped body of no volume (an
          open sheet, which MeshFix closes as two layers back to back and which encloses no solid) are
          counted apart (record.bodies_dropped.input_surface_on_them, why): what their loss costs is bounded
          by the Chamfer, Hausdorff, offset and bounding-box checks, all measured against the whole input.
      max_new_surface_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
        x-unit: "fraction of the area"
        x-source: >
          stated estimate: an open can's end is about 13% of its area, a plate exported without its top
          face 44%; more than half invented is guesswork
        description: >
          Reject a result of which more than this fraction of the area is new surface (hole patches of the
          light step, remesh vertices too far from the input to be projected).
      cells_per_feature:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        x-unit: "cells per feature"
        x-source: >
          the Manifold algorithm (Huang et al. 2018): its flood fill needs a gap about two cells wide to
          enter it and a wall two cells thick to keep its two sides apart
        description: >
          Remesh: octree cell = feature size / this. The feature size is the feature_percentile-th
          percentile of the part's wall thickness and gap width (rays along the normals from surface
          samples).
      feature_percentile:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 5
        x-unit: "%"
        x-source: "stated choice: a low percentile, so that thin walls and narrow slots count, but not the few samples at sharp corners"
        description: Percentile of the sampled thicknesses and gap widths taken as the feature size.
      feature_samples:
        type: integer
        minimum: 100
        default: 2000
        x-unit: "- (samples)"
        x-source: "software: a stated choice, not measured"
        description: Surface samples (rays both ways along the normal) for the feature size.
      min_resolution:
        type: integer
        minimum: 100
        default: 2000
        x-unit: "- (octree leaves)"
        x-source: "stated estimate: about 2 cm cells on a 7 cm part; coarser loses the shape before the projection can restore it"
        description: Fewest octree leaves of the remesh, whatever the feature size.
      max_resolution:
        type: integer
        minimum: 1000
        default: 40000
        x-unit: "- (octree leaves)"
        x-source: >
          measured on a 7x5x3 cm box: 5,000 leaves 0.4 s, 20,000 2.4 s, 80,000 32 s (160,000 to 640,000
          output faces); the projection takes the offset away at any resolution, so finer cells only
          resolve finer features
        description: Most octree leaves of the remesh; time and memory grow with the leaves.
      project:
        type: boolean
        default: true
        x-unit: "-"
        x-source: "software: projected, no shell offset remains; the plain remesh is inflated by about one cell"
        description: Project the remesh's vertices onto the input's surface; false gives the plain remesh.
      project_max_cells:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        x-unit: "cells"
        x-source: >
          measured: the shell lies within 0.77 cells of a box's surface, further around features thinner
          than a cell; at 1 cell, 56% of Thingi10K 61460's remesh (0.6 mm features) stayed off its input,
          at 2 cells 6%; at 3 cells the caps over 10 mm holes of a test box were pulled onto their rims
        description: >
          Remesh vertices further than this many cells from the input are not projected: they span a hole
          (or fill a gap narrower than the cells) and are new surface, recorded as such; vertices within reach
          that the projection holds back short of the input at sharp edges are not, and stay in every check
          (record.remesh.vertices_held_back, held_back_distance_m).
      project_relax_iterations:
        type: integer
        minimum: 0
        default: 10
        x-unit: "- (rounds)"
        x-source: >
          measured: without these rounds Thingi10K 771610's box grows 0.84 mm at a sharp edge, after 10
          rounds 0.12 mm
        description: >
          Rounds in which each vertex the projection held back (its own closest point would fold a triangle:
          at sharp edges and a sheet's free edge) is offered instead the input's surface point closest to its
          neighbours' centroid, as far as no triangle folds; it slides along the surface onto the edge rather
          than staying up to a cell off it. 0 = no such rounds (held-back vertices stay where the
          projection left them).
      distance_samples:
        type: integer
        minimum: 100
        default: 4000
        x-unit: "- (samples)"
        x-source: "software: a stated choice, not measured"
        description: Surface samples per mesh for the Chamfer and Hausdorff distances and for the offsets.
      max_hausdorff_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        x-unit: "fraction of the diagonal"
        x-source: >
          stated choice: 3.5 mm on a 7 cm part; it bounds what the 95th-percentile offset leaves out, such
          as a remesh's triangles cutting sharp edges by up to a cell
        description: Reject when the symmetric Hausdorff distance (new surface left out of the result's samples) exceeds this fraction of the input's bounding-box diagonal.
      max_chamfer_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.005
        x-unit: "fraction of the diagonal"
        x-source: "stated choice: 0.35 mm on a 7 cm part"
        description: >
          Reject when the mean symmetric (Chamfer-L1) distance (new surface left out of the result's samples,
          as for Hausdorff) exceeds this fraction of the bounding-box diagonal.
      max_offset_mm:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        x-unit: "mm"
        x-source: >
          stated reason: an offset on each side goes twice into a grasp's width: 0.2 mm a side is 0.4 mm
          of width, under a tenth of the collide clearance (5 mm) and below a Panda pad's compliance
        description: >
          Reject when the result's surface lies further than this (95th percentile of the signed offsets
          of its samples, new surface left out) outside or inside the input. The 95th, not the maximum: a
          remesh's triangles cut sharp edges by up to a cell (Hausdorff bounds that), and the offset is the
          systematic shift of the surface.
      max_bbox_growth_mm:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        x-unit: "mm"
        x-source: "stated reason: as max_offset_mm (a growth goes into a grasp's width)"
        description: >
          Reject when the bounding box grows by more than this in any of its six directions, unless the
          growth comes only from new surface (a cap over a hole) and the part on the input stays within it; the
          record then says why (bbox_growth_why).
      max_area_ratio:
        type: number
        exclusiveMinimum: 1
        default: 1.5
        x-unit: "-"
        x-source: >
          stated reason: an open surface whose holes are wider than the octree cells comes back as a thin
          two-sided shell, of about twice the input's area; a faithful remesh keeps about the input's area
        description: >
          Largest surface area of the remesh relative to the input. Above it the remesh is retried at 1/4
          and 1/16 of the resolution, and the object rejected if it still is.
      max_volume_change:
        type: number
        exclusiveMinimum: 0
        default: 0.15
        x-unit: "fraction of the volume"
        x-source: "stated choice, not measured"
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
        x-unit: "fraction of the faces"
        x-source: >
          the paper's decimation factor 0.6, read as the fraction of faces removed, as trimesh's and
          fast-simplification's target_reduction
        description: >
          Fraction of the faces REMOVED (target_reduction): the decimated mesh keeps about 40% of the
          faces at the default.
      aggression:
        type: number
        minimum: 0
        maximum: 10
        default: 7
        x-unit: "-"
        x-source: "fast-simplification's default agg (7.0)"
        description: fast-simplification's agg; higher collapses more per pass (faster, coarser).
      max_hausdorff_rel:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        x-unit: "fraction of the diagonal"
        x-source: "stated choice: as repair.max_hausdorff_rel"
        description: Reject the decimated mesh when it is further than this (fraction of the diagonal) from the repaired one.
      distance_samples:
        type: integer
        minimum: 100
        default: 4000
        x-unit: "- (samples)"
        x-source: "software: as repair.distance_samples"
        description: Surface samples per mesh for the distance check.
      on_failure:
        enum: [keep, reject]
        default: keep
        x-unit: "-"
        x-source: "stated reason: a mesh too coarse to decimate (a 12-triangle box cannot lose 60% of its faces) is still a valid object"
        description: >
          When no step of the reduction back-off keeps the mesh closed and within max_hausdorff_rel:
          keep passes the repaired mesh on undecimated (recorded as reduction_used 0), reject turns the
          object away.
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
        x-unit: "- (points)"
        x-source: >
          stated estimate: 1000 points x 3 rays x 4 rotations x 2 meshes gives about 20,000 candidates
          per object, above the paper's average of 11,600 (391 M over 33,710 objects)
        description: Surface points sampled per mesh (the repaired and the decimated mesh each).
      rays_per_point:
        type: integer
        minimum: 1
        default: 3
        x-unit: "- (rays)"
        x-source: "stated choice (see points: the candidates per object it gives)"
        description: Rays cast from each point into the object, inside the cone around -n.
      cone_angle_deg:
        type: number
        exclusiveMinimum: 0
        maximum: 90
        default: 30
        x-unit: "deg"
        x-source: "stated choice, not measured: a half-angle of 15 degrees about -n"
        description: >
          Vertex (full) angle of the ray cone; a ray leaves within half of it of -n, and a hit is
          antipodal when its normal is within half of it of -n of the origin.
      rotations:
        type: integer
        minimum: 1
        default: 4
        x-unit: "- (approach directions)"
        x-source: "stated choice: 90 degrees apart (see points: the candidates per object it gives)"
        description: Approach directions per contact pair, evenly spaced about the contact line.
      min_width:
        type: number
        minimum: 0
        default: 0.002
        x-unit: "m"
        x-source: "stated choice, not measured"
        description: Drop contact pairs closer than this.
      surface_offset:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6
        x-unit: "m"
        x-source: "numerical: far below any feature a grasp can feel, enough for a ray not to hit the triangle it leaves"
        description: Rays start this far inside the surface, so they do not hit their own triangle.
      meshes:
        type: array
        items: {enum: [repaired, decimated]}
        minItems: 1
        uniqueItems: true
        default: [repaired, decimated]
        x-unit: "- (names)"
        x-source: "the paper samples on both the repaired and the decimated mesh"
        description: Which meshes to sample on.
  collide:
    type: object
    additionalProperties: false
    default: {}
    description: Gripper-vs-object collision filter (python-fcl), against the repaired mesh.
    properties:
      approach:
        type: boolean
        default: true
        x-unit: "- (on/off)"
        x-source: >
          the real hand's path (issue "Labels a real hand would give"): a robot brings the open hand in
          from a pre-grasp pose along its approach, so a pose that is free but that the hand cannot reach
          that way (a palm sweeping through an overhang) is not a grasp it can make
        description: >
          Keep only the candidates whose hand, open as checked here, reaches its pose along its
          approach (gripper +z) from behind the part without meeting it (the swept boxes against the
          repaired mesh, exact; grasps/approach.py). false: the pose alone is checked, as before.
      clearance:
        type: number
        minimum: 0
        default: 0.005
        x-unit: "m"
        x-source: >
          stated estimate: a pad is flat and square to the closing axis while the surface may lean up to
          half the cone angle: an 18.5 mm Panda pad tilted 15 degrees reaches about 3.4 mm past its
          centre, a 37.5 mm 2F-85 pad about 5 mm, so smaller clearances reject most grasps on flat faces
        description: >
          Each finger is opened this much further than the grasp width, per side (never past the
          gripper's max_width), before checking.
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
        x-unit: "- (clusters per object, per gripper)"
        x-source: "the paper's counts: 2000 grasps per object for the Franka Panda, 5000 for the 2F-85 (GraspFactory, Section 3.3)"
        description: Clusters (= grasps to evaluate) per object, per gripper.
      default_n_clusters:
        type: integer
        minimum: 1
        default: 2000
        x-unit: "- (clusters per object)"
        x-source: "stated choice: the smaller of the paper's two counts"
        description: For grippers not named in n_clusters.
      linkage:
        enum: [average, complete, single, weighted]
        default: average
        x-unit: "-"
        x-source: >
          stated reason: average (UPGMA) works with any metric (the SE(3) distance is not Euclidean, so
          Ward's criterion does not apply), and unlike single linkage it does not chain neighbouring
          grasps into long clusters
        description: Linkage of the agglomerative clustering (scipy.cluster.hierarchy).
      symmetric:
        type: boolean
        default: true
        x-unit: "-"
        x-source: >
          stated reason: a parallel-jaw gripper turned half a turn about its approach axis makes the
          same grasp, so two representatives are never spent on one grasp
        description: Use min(d(g1, g2), d(g1, g2 Rz(pi))) as the distance.
      translation_point:
        enum: [tcp, base]
        default: tcp
        x-unit: "-"
        x-source: >
          stated reason: the tcp (the point between the pads) is what the grasp is about; the gripper
          base, about 0.1 m behind it, turns small rotations into large translations
        description: Where the translation in d is measured.
      rotation_scale:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        x-unit: "m/rad"
        x-source: >
          stated choice: the paper adds metres and radians unscaled (rotation_scale 1.0); on parts of a
          few cm that lets orientation swamp position, so one radian weighs like 5 cm
        description: >
          d = ||t1 - t2|| [m] + rotation_scale * arccos(|q1.q2|) [rad].
      exact_max:
        type: integer
        minimum: 2
        default: 12000
        x-unit: "- (grasps)"
        x-source: >
          memory: the condensed distance matrix holds n(n-1)/2 float64 and scipy copies it once;
          20,000 grasps exactly need about 3.2 GB
        description: >
          Up to this many grasps the exact method runs (condensed distance matrix). Above it, a
          deterministic two-level scheme: seeded k-means in an embedding of the metric splits the grasps
          into blocks of at most exact_max, each block is clustered exactly into a share of the clusters
          proportional to its size (see graspfactory.grasps.cluster).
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
      convex_first:
        type: boolean
        default: true
        x-unit: "-"
        x-source: "software: a part already convex within the bound needs no search, and one hull is the fewest shapes for the simulator"
        description: >
          First pass: a part whose convex hull lies within the surface bound everywhere (Hausdorff) is its
          own one part, with no search.
      threshold:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        x-unit: "fraction of the diagonal"
        x-source: "CoACD's default concavity threshold"
        description: CoACD concavity threshold (smaller = more parts).
      max_convex_hull:
        type: integer
        default: 32
        x-unit: "- (parts)"
        x-source: "stated choice, not measured: a cap on the shapes the simulator steps per object"
        description: >
          Cap on parts (-1 = none); CoACD's parts are merged down to it, except where every merge left
          would give a hull of more than max_ch_vertex vertices (merge volume): then more parts remain.
      merge:
        enum: ["coacd", "volume", "none"]
        default: "volume"
        x-unit: "-"
        x-source: >
          measured: CoACD's own merge pass evaluates its concavity metric for every pair (75 of 100 s of
          CoACD on the top plate); the volume merge does the same job cheaply
        description: >
          How CoACD's parts are merged down to max_convex_hull. coacd: CoACD's own pass; volume: greedy,
          the pair whose merged hull adds the least volume first
          (graspfactory.physics.decompose.merge_hulls), also below the cap while a merge adds under
          merge_added_volume_rel; none: every part CoACD cut.
      merge_added_volume_rel:
        type: number
        minimum: 0
        default: 0.001
        x-unit: "fraction of the volume"
        x-source: "stated estimate: 0.1% of the volume is nothing a finger can feel, and fewer shapes are cheaper to simulate"
        description: >
          Merge volume: below the cap, parts are still merged while the merged hull adds less than this
          fraction of the mesh's volume.
      merge_forced_max_added_rel:
        type: number
        minimum: 0
        default: 0.01
        x-unit: "fraction of the volume"
        x-source: >
          measured on the elbow joint (bench/perf/bench_decompose.py): with the vertex cap and no such
          bound the cheap merges were all barred and the next ones bridged concavities (49 parts, one
          merge adding 54% of its volume, the union 1.7 mm off the mesh); at 1%, 61 parts and 0.46 mm;
          without the vertex cap its forced merges added at most 1.1%
        description: >
          Merge volume: above max_convex_hull, a merge is still skipped when it would add more than this
          fraction of the mesh's volume.
      preprocess_mode:
        enum: ["auto", "on", "off"]
        default: "off"
        x-unit: "-"
        x-source: "stated reason: repair hands over a closed manifold already, and the voxel remesh moves the surface"
        description: CoACD's manifold preprocessing (a voxel remesh at preprocess_resolution).
      preprocess_resolution:
        type: integer
        minimum: 1
        default: 50
        x-unit: "- (voxels)"
        x-source: "CoACD's default"
        description: CoACD's voxel resolution for its preprocessing (used only when preprocess_mode is not off).
      resolution:
        type: integer
        minimum: 100
        default: 500
        x-unit: "- (samples)"
        x-source: >
          measured (bench/perf/bench_decompose.py, which runs the settings before and these): a coarser
          metric with the shallow tree search below cuts the default parts several times faster, and with
          the volume merge their union lies closer to the mesh than with the deeper search
        description: CoACD sampling resolution of its concavity metric (CoACD's default 2000).
      mcts_iterations:
        type: integer
        minimum: 1
        default: 10
        x-unit: "- (iterations)"
        x-source: "measured: as resolution"
        description: CoACD tree-search iterations per cut (CoACD's default 150).
      mcts_nodes:
        type: integer
        minimum: 1
        default: 5
        x-unit: "- (nodes)"
        x-source: "measured: as resolution"
        description: CoACD tree-search child nodes per level (CoACD's default 20).
      mcts_max_depth:
        type: integer
        minimum: 1
        default: 1
        x-unit: "- (levels)"
        x-source: "measured: as resolution. A shallower search cuts less well and leaves more parts to merge, which the volume merge does cheaply"
        description: CoACD tree-search depth (CoACD's default 3).
      max_faces:
        type: integer
        minimum: 0
        default: 10000
        x-unit: "- (faces)"
        x-source: >
          measured (bench/validation/bench_surface.py's meshes, CoACD on one thread): CoACD's time grows faster
          than the faces it cuts; GRASPA's pear scan took 9.4 CPU-s at 20,000 faces, 2.4 at 10,000 and 1.1 at
          6,000 (its parts' 99th percentile distance 2.64, 2.36 and 1.65 mm), against the 10 CPU-s budget per object
        description: >
          CoACD cuts a quadric-decimated closed copy of a mesh of more faces than this (where one can be made);
          the parts are still judged against the mesh itself. 0: always the mesh itself.
      max_evaluations:
        type: integer
        minimum: 1
        default: 250
        x-unit: "- (part evaluations)"
        x-source: >
          measured (one thread, the default search settings): a part evaluation (a tree search over cuts) costs
          10 to 40 ms, and CoACD stops at the iteration that would pass the count, which may be far below it;
          Thingi10K's 49889 (56 faces) needs 1,211 evaluations and 61457 (96 faces) 3,359 (14 and 27 CPU-s).
          Thingi10K's 122126 (368 faces), the slowest object to decompose here, took 10.2 CPU-s in all at 400
          (and 100 at twice the threshold; 357 and 57 evaluations), 9.9 at 250 (205 and 57) and 6.0 at 200
          (111 and 29). 250 keeps it within the 10 CPU-s budget for decompose and lets the default wheel
          (217 evaluations) and GRASPA's medium clamp (231) finish, which at 200 fall back to one convex
          hull each (99th percentile distance 11 and 21 mm instead of 3.8 and 2.4)
        description: >
          Effort bound on CoACD, by count, never by clock: a run that would evaluate more parts than this is
          stopped and run again at twice the threshold with a quarter as many; where that too is stopped, the
          mesh's convex hull (judged by the bound like any parts). The record's coacd_runs lists the runs.
      stall_cpu_s:
        type: number
        exclusiveMinimum: 0
        default: 8
        x-unit: "CPU-s (CoACD's own)"
        x-source: >
          measured: CoACD prints a line as it finishes each part; the longest gap is one evaluation of a whole
          10,000-face mesh (GRASPA's pear: 2.2 s on this project's machine); on the tray of Thingi10K's
          fragmented/49884, which touches itself along its rim, one evaluation ran for minutes. 8 CPU-s keeps a
          stalled object's decompose near the 10 CPU-s budget
        description: >
          A CoACD run that works this many of its own CPU seconds (read from /proc, so a loaded machine does not
          trip it) without printing a line is stopped as stalled, and each body is its convex hull (the record's
          coacd_runs says so). Off where /proc is not there.
      surface_max_faces:
        type: integer
        minimum: 0
        default: 5000
        x-unit: "- (faces)"
        x-source: >
          measured (GRASPA's scissors scan, 65,536 faces): PhysX makes a contact point per mesh vertex near a
          pad, 279 per check, and a trial cost 0.86 CPU-s on the whole mesh against 0.31 on a 5,000-face copy
          and 0.17 on the convex parts; the copy is kept only within the surface bound, so no contact moves
          further than the parts may
        description: >
          An object simulated on its exact surface is simulated on a quadric-decimated copy of this many faces
          where its mesh has more, if the copy is a closed manifold within the surface bound (the record's
          simulated_surface says which); 0: always the mesh itself.
      surface_above_parts:
        type: integer
        minimum: 0
        default: 8
        x-unit: "- (parts)"
        x-source: >
          measured (bench/validation/bench_surface.py, SAPIEN, six Panda grasps per object, CPU-s per
          trial, before and after this setting existed): PhysX's step costs more with every part near the
          hand (Thingi10K's 52863, within the bound: 0.59 on 32 parts, and 0.36 on 15 and 0.31 on 13 where
          max_convex_hull was 16 and 8; the kingpin bolt's 2 parts 0.08 to 0.11), while an exact surface
          costs 0.16 to 0.25 on most objects (52863 0.20). Between 4 and 12 parts the two cross noisily
          (the median of surface over parts per count 0.78 to 1.07; at 8 the kingpin nut 0.19 on its parts
          and 0.16 on its surface, Thingi10K's 138201 0.25 and 0.18; at 9 Thingi10K's 100072 0.21 and
          0.26); above 12 the surface is cheaper on nearly every mesh. 8 is a stated choice within that
          band, by cost alone; no label was looked at
        description: >
          An object whose parts are within the surface bound but number more than this is simulated on
          its exact surface by the engines that can collide one (SAPIEN; record.surface_for: cost),
          whatever out_of_bound says, where PhysX's SDF takes the mesh or its copy (sdf_copy) and its
          simulated surface is the mesh within surface_max_faces faces or its first decimated copy (no
          limit where surface_max_faces is 0); else it stays on its parts (record.surface_not_cheaper).
          The others simulate the parts, within the bound, unflagged. 0: never.
      max_ch_vertex:
        type: integer
        minimum: 8
        default: 64
        x-unit: "- (vertices)"
        x-source: "stated choice, not measured; PhysX takes at most 255 vertices per convex hull"
        description: >
          Vertices per hull at most (or PhysX's 255, whichever is smaller), for CoACD's hulls and the merged
          ones alike (a merge that would give more is skipped); the convex first pass keeps the whole hull
          up to 255.
      distance_samples:
        type: integer
        minimum: 100
        default: 20000
        x-unit: "- (samples)"
        x-source: >
          stated reason: a 99th percentile of 2 x 20,000 samples rests on the 400 farthest, so a groove that
          a part bridges over 1% of the surface shows; the issue that set the bound asks for at least 20,000
        description: >
          Surface samples on each of the mesh and the parts' union (each measured to the other) for the
          union's surface distance and the convex_first test.
      max_p99_mm:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        x-unit: "mm"
        x-source: >
          stated reason: the simulator grasps what it is given, so this distance goes into every contact and
          up to twice into a width; 1 mm is a fifth of the collide clearance (5 mm) and the contact offset
        description: >
          Bound on the 99th percentile of the union's distance to the surface (both ways): with
          max_surface_mm, recorded as record.surface_within_bound.
      max_surface_mm:
        type: number
        exclusiveMinimum: 0
        default: 3.0
        x-unit: "mm"
        x-source: >
          stated reason: where a finger can meet phantom material (a part bridging a groove, a slot or a
          cavity), 3 mm is under the finger's 5 mm clearance in collide; a larger one changes which
          contacts exist, not how precise they are
        description: Bound on the largest distance of the union to the surface (both ways).
      out_of_bound:
        enum: ["surface", "parts", "reject"]
        default: "surface"
        x-unit: "-"
        x-source: >
          measured (bench/validation/bench_surface.py): 10 of the 13 default objects' parts are out of the
          bound with the settings above, and SAPIEN's SDF of the triangle mesh collides the exact surface on
          the CPU (a ring's bore stays open: tests/unit/test_exact_surface.py) at 1.6 to 2.8 times the
          kingpin bolt's cost per trial on its parts; finer CoACD settings cost more than the 10 CPU-s budget
        description: >
          What an object whose parts stay out of the bound gets. surface: engines that can collide a moving
          body's exact surface (SAPIEN) simulate the repaired mesh (record.representation: surface); the
          others (MuJoCo, MJX) simulate the parts and flag the labels. parts: every engine simulates the
          parts and the labels are flagged. reject: the object is rejected with its figures.
  split:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Train / val / test by object, or by group where the manifest gives one. Each object draws u
      in [0, 1) from its own seed (seed, object id, stage "split"), an object of a group from its
      group's name instead (so a group's objects share one split), and the fractions cut [0, 1); an
      object's split never changes when others are added.
    properties:
      fractions:
        type: object
        additionalProperties: false
        required: [train, val, test]
        default: {train: 0.8783525, val: 0.0976174, test: 0.0240301}
        x-unit: "fraction of the objects"
        x-source: "the paper's split: 12,903 / 1,434 / 353 objects (GraspFactory, Section 3.5)"
        description: The share of the objects (or of the groups, where the manifest gives them) in each split.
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
        x-unit: "-"
        x-source: "software: the colliding candidates (about 3/4 of them) are negatives a learner can use; false leaves them out"
        description: >
          Keep the candidates that collide with the object (negatives/*, with the colliding gripper
          parts), apart from the physics failures.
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
        x-unit: "- (objects)"
        x-source: "the paper's grasp-coverage figure shows four objects"
        description: Objects drawn (seeded) for the grasp-coverage plot.
      overlay:
        type: object
        default: {}
        additionalProperties: {type: string}
        x-unit: "- (name -> path)"
        x-source: "software: none by default"
        description: >
          Other datasets' mesh metrics to overlay on the density curves: name -> TSV with columns
          triangles, vertices, edge_length_mean, edge_length_std (metres), as written by
          `graspfactory mesh-metrics` (e.g. from ACRONYM's files).
  benchmark:
    type: object
    additionalProperties: false
    default: {}
    description: >
      The grasp-generator benchmark run by the workflow (docs/benchmark.md): for each gripper, each
      baseline named here scored by graspfactory benchmark on the dataset's own split
      (results/benchmark/<gripper>/<baseline>/), the learned one trained first by graspfactory train
      on the train split (results/benchmark/<gripper>/model/), and their tables side by side
      (results/benchmark/<gripper>/table.md). None by default: the default run makes the dataset only.
    properties:
      baselines:
        type: array
        uniqueItems: true
        items: {enum: [prior, retrieval, learned]}
        default: []
        x-unit: "-"
        x-source: "software: prior, the sampler's collision-free candidates (the floor); retrieval, the nearest training part's grasps; learned, graspfactory train's generator"
        description: The baselines to score, in the tables' order.
      split:
        enum: [train, val, test]
        default: test
        x-unit: "-"
        x-source: "the paper scores unseen objects (its test split)"
        description: Whose objects are scored.
      grasps:
        type: integer
        minimum: 1
        default: 100
        x-unit: "grasps per object and seed"
        x-source: "the paper's simulation table: 100 generated grasps per part"
        description: Grasps scored per object and generator seed.
      seeds:
        type: array
        items: {type: integer}
        minItems: 2
        uniqueItems: true
        default: [0, 1]
        x-unit: "-"
        x-source: "the paper's simulation table: two rounds"
        description: The generators' seeds (the learned baseline trains one model per seed).
      train_steps:
        type: integer
        minimum: 1
        default: 2000
        x-unit: "optimiser steps per model"
        x-source: "software: graspfactory train's default (about a minute per model on one core)"
        description: graspfactory train's --steps for the learned baseline.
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
        x-unit: "-"
        x-source: "stated choice: SAPIEN is the labels' reference, the engine every other is compared with (bench/validation/bench_engines.py)"
        description: >
          The physics engine. sapien: SAPIEN 3 (PhysX 5, CPU), one fresh scene per trial, trials
          spread over processes. mujoco: MuJoCo's C engine on the CPU, one model per object and
          gripper and every trial of every grasp one world of one batch, stepped on threads. mjx:
          MuJoCo XLA on JAX, the same model and batch, on a GPU where JAX sees one (the evaluate rule
          then asks for a GPU) and on JAX's CPU backend otherwise. The protocol, the contact model's
          physical settings and the stores are the same for all three; the engines' numerical
          settings are their own (SAPIEN's below, mujoco's and mjx's under mujoco).
      mujoco:
        type: object
        additionalProperties: false
        default: {}
        description: >
          Numerical settings of the MuJoCo model (engines mujoco and mjx), held to a reference at half
          the step and twice the iterations (bench/validation/bench_engines.py). The physical settings
          (friction, mass, grip force, drive gains, protocol) are the ones of evaluate.
        properties:
          dt:
            type: number
            exclusiveMinimum: 0
            default: 0.004166666666666667
            x-unit: "s"
            x-source: "numerical, stated reason: 1/240, SAPIEN's step here (evaluate.dt), so that both engines' checks fall at the same times"
            description: The time step.
          check_every:
            type: integer
            minimum: 1
            default: 8
            x-unit: "- (steps)"
            x-source: "numerical, stated reason: as SAPIEN's evaluate.check_every (33 ms at 1/240 s)"
            description: Steps per contact check. The batch runs in chunks of this many steps.
          solver:
            enum: [Newton, CG]
            default: Newton
            x-unit: "-"
            x-source: >
              MuJoCo's default, which its modelling guide calls 'the best choice for most models' and
              recommends against slip (with elliptic cones and a large impratio)
            description: MuJoCo's constraint solver.
          iterations:
            type: integer
            minimum: 1
            default: 50
            x-unit: "- (iterations)"
            x-source: >
              numerical: Newton 'usually [converges in] around 5, and rarely more than 20' (MuJoCo modelling
              guide); measured against 100 (MuJoCo's default) in the reference
            description: The solver's iterations at most.
          ls_iterations:
            type: integer
            minimum: 1
            default: 20
            x-unit: "- (iterations)"
            x-source: "numerical, stated choice (MuJoCo's default 50); held to the reference at twice the iterations"
            description: Line-search iterations at most per solver iteration.
          cone:
            enum: [elliptic, pyramidal]
            default: elliptic
            x-unit: "-"
            x-source: >
              MuJoCo's modelling guide recommends elliptic cones 'when grasp stability ... matters' (its
              default is pyramidal); elliptic is isotropic Coulomb friction, as PhysX's
            description: Friction cone.
          impratio:
            type: number
            exclusiveMinimum: 0
            default: 10.0
            x-unit: "-"
            x-source: "MuJoCo's modelling guide gives 10 for manipulation"
            description: >
              Ratio of frictional to normal constraint impedance: it stiffens the tangential resistance
              (MuJoCo's soft friction lets a held part creep) without raising the friction coefficient.
              Between numerical and physical: it sets how fast a part that friction should hold still creeps.
          solref_timeconst:
            type: number
            exclusiveMinimum: 0
            default: 0.01
            x-unit: "s"
            x-source: >
              numerical: MuJoCo's modelling guide gives 0.004-0.01 for crisper rigid contacts (its default
              0.02), and MuJoCo needs at least two time steps (8.3 ms at 1/240 s); see solimp for the
              measured penetration
            description: The contacts' and equalities' constraint time constant.
          solimp:
            type: array
            items: {type: number}
            minItems: 3
            maxItems: 3
            default: [0.97, 0.995, 0.001]
            x-unit: "-, -, m"
            x-source: >
              measured on a 10 mm box gripped across its faces: the least stiff of the settings tried
              whose pads sink into the default set's lightest part (the kingpin nut, 15.7 g) by less than
              penetration_tolerance (1 mm): 0.64 mm (Panda) and 0.89 mm (2F-85) per pad; the stiffer
              (0.99, 0.999) made the labels depend more on the step (see the decisions page)
            description: >
              Physical target, numerical means: the contacts' impedance (dmin, dmax, width; MuJoCo's default
              0.9, 0.95, 0.001). The parts are rigid metal and the pads rigid at this scale, so a pad pressing
              with the full grip force should sink into a part by less than penetration_tolerance. MuJoCo's
              softness is mass-normalised, so the lightest part sinks deepest; lighter parts than the
              default set's need a stiffer setting (or a smaller step).
          multiccd:
            type: boolean
            default: true
            x-unit: "-"
            x-source: >
              measured: without it a flat pad on a flat face touches at one point, which resists no torque,
              and the trials agreed with SAPIEN's on 37% of 60 bearing trials, against 98% with it (MuJoCo 4's
              default)
            description: Several contact points per convex pair.
          hand_armature:
            type: number
            minimum: 0
            default: 2.0
            x-unit: "kg (kg m^2 for the turns)"
            x-source: >
              numerical, stated reason: MuJoCo integrates a position actuator's stiffness explicitly
              (implicitfast is implicit in velocity only), which is stable while hand_stiffness x dt^2 /
              inertia < 4: the palm's own 0.01 kg m^2 about the pivot gives about 170, and the hand shook its
              parts loose in every turn; at 2, 0.87: stable
            description: >
              Reflected inertia on each virtual hand joint. The hand still trails its targets by
              hand_damping / hand_stiffness (20 ms), as in SAPIEN, whose drives are implicit.
      mjx:
        type: object
        additionalProperties: false
        default: {}
        description: "Engine mjx only (it uses the mujoco settings for the model)"
        properties:
          impl:
            enum: [jax, warp]
            default: jax
            x-unit: "-"
            x-source: "software: jax runs on any JAX backend; warp needs warp-lang and an NVIDIA GPU"
            description: "MJX's implementation: jax (XLA, any JAX backend) or warp (MuJoCo Warp, where warp-lang is installed; NVIDIA GPUs only)"
          device:
            type: [string, "null"]
            default: null
            x-unit: "-"
            x-source: "software: JAX's own choice"
            description: "JAX device to run on (e.g. gpu, cpu); null: JAX's default (a GPU where there is one)"
          compile_cache:
            type: [string, "null"]
            default: results/cache/jax
            x-unit: "- (path)"
            x-source: >
              measured (engines/mjx.py, on the strut): a fresh job spends about 12 s loading a compiled shape
              class from the cache instead of about 73 s compiling it
            description: >
              JAX's persistent compilation cache (a directory, relative to the run's working directory; on a
              cluster, on the shared file system), so that the evaluate jobs of a run compile each shape class
              once and load it after; null: none, unless JAX_COMPILATION_CACHE_DIR is set.
      max_grasps:
        type: object
        additionalProperties: {type: integer, minimum: 0}
        default: {franka_panda: 60, robotiq_2f85: 60}
        x-unit: "- (grasps per object, per gripper)"
        x-source: >
          stated choice: sized, when it was set, for a default run of under 20 minutes on 2 cores;
          config.yaml now sets 24 to stay within that, and config.paper.yaml has the paper's 2000 and 5000
        description: >
          Representatives evaluated per object and gripper (a seeded random subset when there are
          more), each in robust.trials trials.
      default_max_grasps:
        type: integer
        minimum: 0
        default: 60
        x-unit: "- (grasps per object)"
        x-source: "stated choice: as max_grasps' default"
        description: For grippers not named in max_grasps.
      mass:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        x-unit: "kg"
        x-source: "the paper gives one uniform mass but no value, so none is assumed here: null, each object's own"
        description: "One uniform mass for every object (the paper's choice), or null: each object's own, its material's density times its repaired volume."
      material:
        enum: [steel, aluminium, abs, pla]
        default: steel
        x-unit: "-"
        x-source: >
          stated reason: the default objects are machine parts (axles, bolts, nuts, bearings, plates).
          Densities: steel 7850 kg/m^3 (EN 1993-1-1, Eurocode 3, 3.2.6), aluminium 2700 (EN 1999-1-1,
          Eurocode 9, 3.2.5), ABS 1050 and PLA 1260 (Stratasys' FDM material data: specific gravity 1.05
          and 1.264, ASTM D792)
        description: The objects' material when mass is null, for its density (graspfactory.physics.protocol).
      density:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        x-unit: "kg/m^3"
        x-source: "software: null, the material's density"
        description: Overrides the material's density when mass is null.
      friction:
        type: number
        minimum: 0
        default: 0.5
        x-unit: "-"
        x-source: >
          the mean Dex-Net's robust grasp metrics assume (Mahler et al. 2016, 2017: mu ~ N(0.5, 0.1)) and
          Isaac Lab's default rigid-body material (0.5 static and dynamic)
        description: >
          Static = dynamic Coulomb coefficient of object and pads (PhysX combines the two materials' by
          averaging; both are this); robust.friction_sigma_rel spreads it.
      gravity:
        type: number
        minimum: 0
        default: 9.81
        x-unit: "m/s^2"
        x-source: >
          standard gravity g_n = 9.80665 m/s^2 (3rd CGPM, 1901), rounded (0.03% more); local gravity on
          Earth ranges from about 9.78 (equator) to 9.83 (poles), 0.3% either way
        description: Gravity along -z.
      dt:
        type: number
        exclusiveMinimum: 0
        default: 0.004166666666666667
        x-unit: "s"
        x-source: >
          numerical, measured (bench/perf/bench_evaluate.py): 1/240 s (PyBullet's default step; SAPIEN 3's
          is 0.01 s), held to references at half the step and at least 120 position iterations (their
          agreement with the labels: docs/validation.md, numerical invariance)
        description: The time step.
      solver:
        enum: [TGS, PGS]
        default: TGS
        x-unit: "-"
        x-source: >
          SAPIEN 3's default and the one Isaac Lab recommends for articulated robots; PhysX's documentation
          (PxSolverType) says TGS 'can lead to improved convergence and handle large mass ratios, long
          chains and jointed systems better' (each hand is an articulation with tendons, its 0.73-0.93 kg
          palm on 10 g virtual links). PGS is not measured here
        description: PhysX's solver.
      pcm:
        type: object
        additionalProperties: {type: boolean}
        default: {franka_panda: false, robotiq_2f85: true}
        x-unit: "- (per gripper)"
        x-source: >
          measured against each gripper's high-accuracy reference: for the
          Panda, PCM made box-against-thin-hull contacts flip their normal and report a centimetre of
          penetration at once (read as unstable), squeezed parts out while closing, or tripled the grip
          force; each of the Panda's disagreements went back to that, and all go away without PCM. The
          2F-85 agrees with its reference less often without PCM (92% against 99%)
        description: >
          Per gripper: PhysX persistent contact manifolds (PhysX's own default) or, off, contacts made
          afresh each step.
      default_pcm:
        type: boolean
        default: true
        x-unit: "-"
        x-source: "PhysX's own default"
        description: For grippers not named in pcm.
      position_iterations:
        type: [integer, object]
        minimum: 1
        additionalProperties: {type: integer, minimum: 1}
        default: {franka_panda: 40, robotiq_2f85: 15}
        x-unit: "- (iterations)"
        x-source: >
          measured on a box held across its faces with its centre of mass on the closing axis (one right
          answer: nothing turns it; tests/unit/test_physics.py) and on the analytic grid
          (bench/validation/bench_analytic.py). The Panda's solve converges from 40: of 144 held boxes
          (three sizes, two widths, centred and 5 mm off, friction 0.4-1.0, 0.05-0.8 kg) none turns more
          than 3.0 degrees or creeps more than 2.8 mm, where at 15, 70 turned more than 5 degrees; 40 is
          the smallest count tried at which they stop turning (about 1.8 times the CPU time of 15). The
          2F-85 (with PCM) holds its boxes at 15 within 0.1 mm and 0.1 degrees; on the default objects'
          grasps its labels do not converge with the count at this step (a few grasps flip between 15,
          30 and 60: docs/decisions.md, 2026-12-25). On a wider set (bench/studies/bench_held_boxes.py:
          boxes up to 60 mm off their centre of mass and 0.8 kg, within half their pads' capacity) 3 of
          the Panda's 62 still break that criterion at 40, 22 at 30 and 8 at 60: its solve is not
          monotone in the count, and 40 is the best count tried, not a converged one
        description: >
          PhysX position iterations per step (the object and the hand; PhysX solves a contact at the larger
          of its two bodies' counts), one number for every gripper or one per gripper (others:
          default_position_iterations).
      default_position_iterations:
        type: integer
        minimum: 1
        default: 15
        x-unit: "- (iterations)"
        x-source: "numerical: the 2F-85's count (see position_iterations)"
        description: For grippers not named in position_iterations, and for scenes without a hand.
      velocity_iterations:
        type: integer
        minimum: 0
        default: 2
        x-unit: "- (iterations)"
        x-source: >
          numerical, measured (bench/perf/bench_evaluate.py; PhysX's and SAPIEN 3's default is 1): held to
          references at 4 and half the step (their agreement: docs/validation.md, numerical invariance);
          4 at the fast step glitched the 2F-85's grip on a bearing grasp (docs/decisions.md, 2026-12-25)
        description: PhysX velocity iterations per step (objects and hands).
      patch_radius:
        type: number
        minimum: 0
        default: 0.0
        x-unit: "m"
        x-source: >
          PhysX's default (none). No source sizes a patch for these pads; at 10 mm it changed one of 45 turns
          in bench/validation/bench_analytic.py's rotation grid without PCM
        description: >
          PhysX torsional patch radius of the finger and part shapes: torsional friction from the contact's
          compression, growing with its depth; 0: none beyond what the spread of the contact points gives.
          PhysX's documentation says it acts only on friction patches with a single anchor. PhysX 5's TGS
          contact setup takes the torsional radius of a patch as max(min_patch_radius, sqrt(penetration x
          patch_radius)): Hertz's a = sqrt(R d) with R = patch_radius and d the solver's penetration, which
          is a numerical depth (contact offset, iterations, step), not the pads' compression; so this is a
          numerical setting here, and min_patch_radius, a declared radius, is the physical one.
      pad_model:
        enum: [box, soft]
        default: box
        x-absent-means-default: true  # a config from before it was added made its labels with the box
        x-unit: "-"
        x-source: >
          box: every label so far. soft: measured in SAPIEN and MuJoCo (bench/studies/bench_anchors.py, pads
          soft: a face's twist 1.04-1.12 times a uniformly pressed pad's, an edge's less, a corner's less
          still, the slide mu N; docs/decisions.md, 2026-12-25), built in the SAPIEN and MuJoCo engines
          (MJX builds box only)
        description: >
          How a pad's friction acts. box: the engine's contact friction on the pad's box (PhysX resists twist
          at two anchors, MuJoCo at its contact points: a flat pad's corners). soft: the pad's contact carries
          the normal force only, and its friction is one soft-finger contact at the centre of its patch
          (physics.pads: the elastomer as an elastic foundation under that force): mu N along the face, mu N
          r_t about its normal, r_t the patch's lever (SAPIEN: a D6 drive from the pad to the part; MuJoCo:
          spatial tendons through the patch's centre with that dry friction). Needs pad_tiles [1, 1].
      pad_tiles:
        type: [array, object]
        items: {type: integer, minimum: 1}
        minItems: 2
        maxItems: 2
        additionalProperties: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
        default: {franka_panda: [1, 1], robotiq_2f85: [1, 1]}
        x-absent-means-default: true  # a config from before it was added made its labels as its default does
        x-unit: "- (tiles across the pad's width, along its length)"
        x-source: >
          [1, 1] is the pad as one box, as every label so far was made. Measured in SAPIEN and MuJoCo
          (bench/studies/bench_anchors.py; the figures on the docs' decisions page): one box resists twist at
          its corners; tiles lower that, but not to a uniformly pressed pad's, since both solvers share the
          normal force freely among contacts that press the same way (nothing ties a tile's share to its
          compression) and move it outward as the twist grows. So tiles are a measured option here, not yet
          the pads' twist model
        description: >
          Each pad's box as this many boxes on a regular grid that fill it, overlapping a little at the
          seams (physics.hand.tiled; the same surface, mass and collision geometry for collide and the
          approach, more contact pairs for the engines), so that a flat contact's friction acts at the tiles'
          corners rather than the pad's. One pair for every gripper or one per gripper (others:
          default_pad_tiles).
      default_pad_tiles:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 2
        maxItems: 2
        default: [1, 1]
        x-absent-means-default: true
        x-unit: "- (tiles)"
        x-source: "the pad as one box (see pad_tiles)"
        description: For grippers not named in pad_tiles.
      min_patch_radius:
        type: number
        minimum: 0
        default: 0.0
        x-unit: "m"
        x-source: "PhysX's default (none); no source sizes a patch for these pads (see patch_radius)"
        description: "PhysX minimum torsional patch radius: torsional friction on every contact, however shallow; 0: none."
      sdf_spacing:
        type: number
        exclusiveMinimum: 0
        default: 0.001
        x-unit: "m"
        x-source: >
          stated estimate, with the cost measured: PhysX samples the signed distance on a grid of this
          spacing and interpolates it trilinearly, which is exact on a flat face and rounds a sharp edge by
          up to about half a cell (0.5 mm here, within the 1 mm bound on the parts); cooking costs 0.1-1.6
          CPU-s per object and process at 1 mm on the default objects, 4 times that at 0.5 mm
          (SAPIEN 3.0.3; SAPIEN's default is 10 mm)
        description: >
          SAPIEN: the grid spacing of the signed distance field of an object simulated on its exact surface
          (decompose record.representation: surface).
      contact_offset:
        type: number
        exclusiveMinimum: 0
        default: 0.001
        x-unit: "m"
        x-source: >
          numerical, measured: at 2 mm, half of the contacts on finely decomposed parts carried no force (up
          to 23 pairs per finger on the bearing); 1 mm is still above the largest relative motion per step
          (the fingers close at up to 0.2 m/s, 0.83 mm a step: measured peaks 145 mm/s Panda, 199 mm/s 2F-85
          pad, at the widest grasps). SAPIEN 3's default is 10 mm
        description: >
          PhysX contact offset of every shape: two shapes get contacts once they are within the sum of their
          offsets, touching or not, and the solver pays for each such contact point.
      max_depenetration_velocity:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        x-unit: "m/s"
        x-source: >
          stated choice: six times the protocol's 0.31 m/s peak hand speed, and 8.3 mm a step at 1/240 s,
          more than the 1 mm an overlap may start with. PhysX's default is unbounded: a finger that sinks
          into a part is then pushed out at once, which can eject the part or blow the step up (read as
          unstable), and which changes with the time step
        description: Fastest speed at which PhysX pushes overlapping bodies apart (object and hand links).
      open_clearance:
        type: number
        minimum: 0
        default: 0.005
        x-unit: "m"
        x-source: >
          protocol, stated reason: the default of collide.clearance, sized there from the pad tilt (a flat
          pad on a surface leaning 15 degrees reaches 3.4 mm (Panda) to 5 mm (2F-85) past its centre); the
          real hands open to a commanded width, which no source ties to a grasp
        description: >
          Each finger starts this far outside the grasp width (never past max_width, so Panda grasps wider
          than 70 mm start with less), as collide checked.
      finger_stiffness:
        type: number
        exclusiveMinimum: 0
        default: 10000.0
        x-unit: "N/m (four-bar: N m/rad per m^2 of bar length squared)"
        x-source: >
          drive model, stated reason: the value only sets how the fingers follow their ramp (1.25 mm behind
          it at 125 mm/s); no source gives the real drives' impedance. The targets end 10 mm (Panda) or 0.2
          rad (2F-85) past the closed limit, beyond the 7 mm (70 N / 1e4 N/m) and at most 0.175 rad at which
          the drive reaches its force limit, so a finger stopped by a part always pushes with closing_force,
          as the real hands grip under force control (libfranka's grasp(width, speed, force); the 2F-85's
          FORCE register sets its motor current)
        description: >
          Finger position drive (four-bar: scaled by the bar length squared, 32.6 N m/rad at the 2F-85's
          57.1 mm bar).
      finger_damping:
        type: number
        minimum: 0
        default: 100.0
        x-unit: "N s/m (four-bar: scaled as finger_stiffness)"
        x-source: >
          drive model, stated reason: with the 1 kg finger_armature a Panda finger's drive is a 15.8 Hz
          oscillator at a damping ratio of 0.50 (4.1 without the armature); a 2F-85 driver, whose pad joint
          carries the armature too, about 11 Hz at 0.35. At its force limit a finger could still move at
          70 N / 100 N s/m = 0.7 m/s, far above the closing ramp, so damping does not slow closing
        description: Finger drive damping.
      finger_armature:
        type: number
        minimum: 0
        default: 1.0
        x-unit: "kg (four-bar: kg m^2 per m^2 of bar length squared)"
        x-source: >
          stated reason, measured: the real fingers are driven through a gearbox, so their effective mass is far above the
          links'. Without it the 2F-85's drivers chattered at +-10 rad/s about a still position (its
          tendon-coupled links weigh 20-30 g) and squeezed some parts with 1-5 kN for a 100 N grip; with 1.0
          the chatter and the spikes are gone (mean grip force at most 343 N in its high-accuracy reference,
          against 5.2 kN)
        description: Reflected drive inertia on each finger joint.
      hand_stiffness:
        type: number
        exclusiveMinimum: 0
        default: 100000.0
        x-unit: "N/m (x, y, z); N m/rad (yaw, roll, pitch)"
        x-source: >
          drive model, stated reason: stiff enough that a held 1.2 kg part sags the hand by 0.12 mm; with
          hand_damping the hand follows its schedule 20 ms late (c/k) without overshoot. Not a real arm's
          impedance: the protocol moves a free hand (the paper moved a whole Panda robot, and gives no drive
          settings)
        description: The virtual hand joints' position drive.
      hand_damping:
        type: number
        minimum: 0
        default: 2000.0
        x-unit: "N s/m (x, y, z); N m s/rad (yaw, roll, pitch)"
        x-source: >
          drive model, stated reason: over-damped (damping ratio 3.0-3.5 on z for the hands alone, 2.2 with a
          1.2 kg part), time constant c/k = 20 ms. Measured (a 50 mm box, both grippers, 0.2 and 1.2 kg): the
          hand trails its scheduled target by up to 5.7 mm at the lifts' 0.31 m/s peak and by 5-8.5 degrees
          in the turns, so the perturbations are the schedule smoothed by about 20 ms
        description: The virtual hand joints' drive damping.
      close_time:
        type: number
        exclusiveMinimum: 0
        default: 0.4
        x-unit: "s"
        x-source: >
          protocol, stated reason: the real fingers cross the 5 mm clearance in 0.1 s (Panda) or 0.03-0.07 s
          (2F-85), well within 0.4 s. The ramp moves a Panda finger at 37.5-125 mm/s (grasp width 0-70 mm;
          measured peaks 58-145 mm/s, the drive overshooting the ramp's start), up to 2.9 times the Franka
          hand's 50 mm/s per finger (secondary sources), and a 2F-85 pad at measured peaks of 74-199 mm/s (up
          to 164 mm/s along the closing axis) against Robotiq's 20-150 mm/s (manual, secondary; per finger or
          gap, not said); the ramp's speed sets how hard the fingers meet the part
        description: >
          Time to ramp the finger targets from open to past closed (object gravity off); closing ends sooner
          once the grip is set (grip_hold; measured on boxes 10-75 mm wide: after 0.17-0.37 s).
      grip_hold:
        type: [number, "null"]
        minimum: 0
        default: 0.05
        x-unit: "s"
        x-source: >
          protocol, stated reason: as contact_grace (three checks, 67 ms at check_every 8); measured
          (bench/perf/bench_evaluate.py): 1.2x faster, 100% (Panda) / 98.1% (2F-85) agreement with the 100/8
          reference, and the independent references, which run the whole ramp, agree on 96.8-100%
        description: >
          Time both pads must touch with every finger drive at its force limit before closing ends (the grip
          is set; the rest of the ramp would change nothing). null: the ramp always runs the whole close_time.
      settle_time:
        type: number
        minimum: 0
        default: 0.2
        x-unit: "s"
        x-source: >
          protocol, stated reason (the paper gives none): ten of the hand drives' 20 ms time constants, while
          a part the grip cannot carry falls 0.20 m in 0.2 s (past max_slip after 0.10 s) and fails before any
          perturbation
        description: Time with gravity on before the perturbations.
      max_slip:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        x-unit: "m"
        x-source: >
          protocol, stated reason: 5 cm is more than either pad is long (18.5 mm Panda, 37.5 mm 2F-85): the
          point that was held has left the pads; it is half the paper's 100 mm real-robot lift. Measured: no
          ACRONYM grasp slides 5 cm (bench/validation/bench_acronym_evaluate.py)
        description: >
          How far the grasp point (the object point at the TCP when the hand closed) may move relative to the
          palm between closing and the end and still succeed (more: failure 'slipped').
      check_every:
        type: integer
        minimum: 1
        default: 8
        x-unit: "- (steps)"
        x-source: >
          numerical, measured (bench/perf/bench_evaluate.py): 8 = 33 ms at 1/240 s, under contact_grace and
          grip_hold (50 ms: a gap is called at the third contactless check, 67 ms); the independent
          references, which check every step (and halve the step and the contact offset), agree with these
          labels on 96.8-100%
        description: Contacts are checked every this many steps.
      contact_grace:
        type: number
        minimum: 0
        default: 0.05
        x-unit: "s"
        x-source: >
          protocol, stated reason: a part that has let go falls 12 mm in 0.05 s (22 mm by the third check,
          67 ms), far beyond the 1 mm contact offset, so a real loss does not come back; shorter gaps are
          solver flicker. The paper counts contact 'during the entire simulation' and states no tolerance
        description: >
          Time without contact on both fingers before contact_throughout counts the grasp lost, and before
          closing ends in no_contact.
      max_speed:
        type: number
        exclusiveMinimum: 0
        default: 20.0
        x-unit: "m/s"
        x-source: >
          numerical bound, stated reason: the protocol's moves peak at 0.31 m/s (lifts) and 4.9-8.2 rad/s
          (turns: 1.6 m/s at 0.2 m from the pivot; measured 0.33 m/s at a held box's centre), so 20 m/s is an
          order of magnitude beyond any motion the hand gives. It is close to a fall, though: a part dropped
          as the 2F-85's settle begins would reach 17.7 m/s by the end of its protocol (between_at_end stops
          such runs early, physics/protocol.py point 6)
        description: Object speed above which the simulation is unstable.
      max_penetration:
        type: number
        exclusiveMinimum: 0
        default: 0.01
        x-unit: "m"
        x-source: >
          numerical bound, stated reason: 10 mm is more than either pad is thick (6 mm Panda, 7 mm 2F-85) and
          ten contact offsets: a finger that deep has passed through its pad, which no grip force does to a
          rigid part; the Panda's PCM normal flips reported a centimetre at once (see pcm)
        description: >
          Penetration after the first step beyond which the simulation is unstable (a start inside the part
          is initial_collision at any depth).
      penetration_tolerance:
        type: number
        exclusiveMinimum: 0
        default: 0.001
        x-unit: "m"
        x-source: >
          numerical, stated reason: 1 mm is the contact offset and the bound decompose records on how far its
          convex parts lie from the mesh collide checked (max_surface_mm), a fifth of the 5 mm opening
          clearance: a shallower overlap can come from the convex parts rather than the grasp
        description: >
          Overlap at the first step that counts as an initial collision, however deep (checked before the
          instability bounds).
      workers:
        type: integer
        minimum: 0
        default: 0
        x-unit: "- (processes)"
        x-source: "software: the job's threads, which Snakemake gives it"
        description: Worker processes (0 = the job's threads).
      record_per_reason:
        type: integer
        minimum: 0
        default: 2
        x-unit: "- (grasps per outcome)"
        x-source: >
          not physics, stated reason: each recorded grasp is re-simulated with its states and must repeat its
          label (a determinism check); at 2 a job re-simulates at most 12 grasps (6 outcomes)
        description: Grasps recorded per outcome (successes, and each failure reason).
      approach:
        type: object
        additionalProperties: false
        default: {}
        description: >
          The hand's approach (graspfactory.grasps.approach, applied by
          graspfactory.physics.stages.trial_starts for every engine): each trial's hand, open to its
          start opening and with its own pose error, comes in along its approach from behind the
          part and starts where it first meets the part as the engine simulates it (or the support
          plane), stop_gap before that contact; where nothing of the part then lies between its pads
          the trial is an initial_collision, not simulated. Each trial's stop is stored
          (trial_approach_stop).
        properties:
          enabled:
            type: boolean
            default: true
            x-unit: "- (on/off)"
            x-source: >
              the real hand (issue "Labels a real hand would give"): a robot brings the open hand in
              along its approach and stops on contact (the Franka's joints are compliant, and its
              controller stops on a contact force); without it a trial whose hand overlaps the part at
              its pose is an initial_collision however little it overlaps
            description: >
              Start each trial where its hand stops on its way in; false: at its pose, as before
              (an overlap there is an initial_collision).
          stop_gap:
            type: number
            minimum: 0
            maximum: 0.005
            default: 0.0005
            x-unit: "m"
            x-source: >
              stated choice, range 0-2 mm: the hand starts this far before the first contact, so that the
              engine's first step finds no overlap (penetration_tolerance is 1 mm) and no contact force
              (PhysX's rest offset is 0; the contact offset, 1 mm per shape, makes points without force);
              a real hand stopped by its contact force stands within about a millimetre of the first
              contact (an estimate: the Franka stops on a contact force of a few newtons against pads a
              few millimetres of elastomer thick)
            description: How far before the first contact on its path the hand starts.
          resolution:
            type: number
            exclusiveMinimum: 0
            maximum: 0.001
            default: 0.0001
            x-unit: "m"
            x-source: >
              numerical, stated choice: the bisection for the first contact stops within this of it (on the
              free side); 0.1 mm is a fifth of stop_gap and a tenth of penetration_tolerance
            description: Tolerance of the first contact's distance along the path.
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
          trials:
            type: integer
            minimum: 1
            default: 5
            x-unit: "- (trials)"
            x-source: "stated choice, not measured: p in steps of 0.2, at five times the cost of the nominal label alone"
            description: "K, trials per grasp (1: the nominal trial alone)."
          threshold:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.5
            x-unit: "-"
            x-source: "stated choice: a grasp held in at least half of its trials"
            description: Success = the fraction of successful trials is at least this.
          friction_sigma_rel:
            type: number
            minimum: 0
            maximum: 0.33
            default: 0.2
            x-unit: "fraction of the nominal"
            x-source: "Dex-Net's configuration: sigma_friction_coef 0.1 about its friction_coef 0.5"
            description: The friction coefficient's standard deviation, relative to the nominal.
          mass_sigma_rel:
            type: number
            minimum: 0
            maximum: 0.33
            default: 0.1
            x-unit: "fraction of the nominal"
            x-source: "stated choice, no source: what a part's drawing does not say (alloy, hollows, inserts)"
            description: The object mass's standard deviation, relative.
          force_sigma_rel:
            type: number
            minimum: 0
            maximum: 0.33
            default: 0.1
            x-unit: "fraction of closing_force"
            x-source: >
              stated choice: the 2F-85 sets its force through the motor current limit (its manual: FORCE 'will
              fix the maximum current sent to the motor'), not a force sensor
            description: The grip force's standard deviation, relative to the gripper's closing_force.
          translation_sigma:
            type: number
            minimum: 0
            default: 0.002
            x-unit: "m"
            x-source: >
              stated choice: calibration and pose-estimation error; below Dex-Net's 5 mm (grasp) and 10 mm
              (object), so that 3 sigma (6 mm) stays near the 5 mm opening clearance per finger
            description: The hand's position error relative to the object, per axis of the gripper frame.
          rotation_sigma_deg:
            type: number
            minimum: 0
            default: 2.0
            x-unit: "deg"
            x-source: "stated choice: as translation_sigma (Dex-Net: 0.001 rad grasp, 0.01 rad object)"
            description: >
              The hand's orientation error about the TCP, per axis of the gripper frame (about the TCP, so that
              a tilt turns the grasp about the point it holds rather than swinging it on the hand's lever).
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
        x-unit: "m (x, y, z), rad (yaw, roll, pitch), s (duration), Hz (frequency)"
        x-source: >
          the kinds of motion from the paper (GraspFactory, Section 3.3), not their sizes: the Panda moves
          'through a set of pre-defined poses' and keeps contact 'during the entire simulation'; the 2F-85
          moves 'along the positive and negative world z-axis' and rotates 'about the world z-axis', and
          succeeds 'if the object remains in between the fingers'. The 0.10 m lifts are the height of the
          paper's real-robot trials (it 'picks up the object 100 mm off the table'); the rest are stated
          choices: the Panda turns the grasp 90 degrees about the closing axis (world x: gravity then pulls
          along the pads' width, not out of the hand), lowers 0.05 m turning back, and shakes 15 mm at
          2.5 Hz (peak 0.24 m/s and 3.7 m/s^2; 30 mm at 5 Hz moved the success rates on ACRONYM's grasps
          by under a point, bench/validation/bench_acronym_evaluate.py --shake); the 2F-85 makes a half
          turn. Durations keep the lifts' peaks at 0.31 m/s and 2.0 m/s^2 (a fifth of g) and the turns at
          4.9-6.2 rad/s (Panda; 31-48 rad/s^2) and 8.2 rad/s (2F-85, 43 rad/s^2); the hand trails them by
          about 20 ms (hand_damping)
        description: >
          Protocol, per gripper: the success criterion (contact_throughout: both fingers keep contact
          to the end; between_at_end: the object is between the pads at the end) and the phases, each
          a smooth move of the virtual hand joints (x, y, z; yaw, roll, pitch about the world axes
          through the start TCP; profile 0.5 - 0.5 cos(pi t/T), peaking at pi/2 times the mean rate)
          or a shake (sinusoid on one axis).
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
