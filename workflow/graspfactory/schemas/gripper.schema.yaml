$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A parallel-jaw gripper as data (data/grippers/<name>/gripper.yaml). Frame convention, for every
  gripper: origin at the gripper base (the flange it mounts by), approach along +z, fingers close
  along x (the left finger on -x, the right on +x), y = z cross x. Lengths in metres, masses in kg,
  forces in N. The README beside each spec derives every number.
type: object
additionalProperties: false
required: [name, max_width, pad, palm, kinematics, mass, closing_force]
properties:
  name: {type: string, pattern: "^[A-Za-z0-9_]+$"}
  description: {type: string, default: ""}
  max_width:
    type: number
    exclusiveMinimum: 0
    description: Largest distance between the pads' inner faces (m).
  min_width:
    type: number
    minimum: 0
    default: 0.0
    description: Smallest distance between the pads (m).
  symmetric:
    type: boolean
    default: true
    description: The gripper is the same after a half turn about its approach axis.
  pad:
    type: object
    additionalProperties: false
    required: [width, length, thickness]
    description: The contact pad of each finger; its inner face is at x = +-width/2 of the grasp.
    properties:
      width: {type: number, exclusiveMinimum: 0, description: "extent along y (m)"}
      length: {type: number, exclusiveMinimum: 0, description: "extent along z (m)"}
      thickness: {type: number, exclusiveMinimum: 0, description: "extent along x (m)"}
  finger:
    type: object
    additionalProperties: false
    required: [thickness, width, base_z]
    description: >
      The finger body below each pad, as one box: along x from `inset` behind the pad's inner face to
      the pad's outer face plus `thickness`, `width` along y, along z from `base_z` (where the finger
      leaves the palm) up to the pad's lower edge.
    properties:
      thickness: {type: number, exclusiveMinimum: 0}
      width: {type: number, exclusiveMinimum: 0}
      base_z: {type: number}
      inset: {type: number, minimum: 0, default: 0.0}
  palm:
    type: array
    minItems: 1
    description: Boxes of the palm (the part that does not move), each {center, size} in the gripper frame.
    items:
      type: object
      additionalProperties: false
      required: [center, size]
      properties:
        center: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        size: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
  links:
    type: object
    additionalProperties: false
    required: [pad]
    description: >
      A four-bar linkage's boxes fitted to its real link meshes, for the right finger (the left is
      the right turned half a turn about z); with it, `finger` is not used. `pad`: the boxes that
      move with the pad (the parallelogram's coupler), in a frame at the pad's inner face centre
      with the gripper's axes (the pad box itself comes from `pad`). `cranks`: the links that turn
      by the driver angle q about their own joints in the palm, at `pivot` (x, z) in the gripper
      frame; their boxes are in the link's frame at q = 0 (the gripper's axes, origin at the
      joint), each turned by `pitch` (rad) about +y.
    properties:
      pad:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [center, size]
          properties:
            center: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
            size: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
      cranks:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [name, pivot, boxes]
          properties:
            name: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
            pivot: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
            boxes:
              type: array
              minItems: 1
              items:
                type: object
                additionalProperties: false
                required: [center, size]
                properties:
                  center: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
                  size: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
                  pitch: {type: number, default: 0.0}
  kinematics:
    description: How the pad centre's depth z depends on the width.
    oneOf:
      - type: object
        additionalProperties: false
        required: [type, tcp_z]
        properties:
          type: {const: prismatic}
          tcp_z: {type: number, description: "pad centre (tool centre point) depth, fixed (m)"}
      - type: object
        additionalProperties: false
        required: [type, gap_offset, gap_cos, gap_sin, q_max, tcp_z_open]
        description: >
          Parallelogram four-bar: width(q) = gap_offset + gap_cos cos q - gap_sin sin q for driver
          angle q in [0, q_max]; each pad moves on a circle of radius sqrt(gap_cos^2 + gap_sin^2)/2,
          so its depth is tcp_z(q) = tcp_z_open + gap_sin/2 (cos q - 1) + gap_cos/2 sin q.
        properties:
          type: {const: four_bar}
          gap_offset: {type: number}
          gap_cos: {type: number}
          gap_sin: {type: number}
          q_max: {type: number, exclusiveMinimum: 0}
          tcp_z_open: {type: number}
  mass: {type: number, exclusiveMinimum: 0}
  closing_force:
    type: number
    exclusiveMinimum: 0
    description: Grip force used in simulation (N).
  force_range:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
    description: The maker's [min, max] grip force (N).
  acronym:
    type: object
    additionalProperties: false
    required: [type, gripper_from_acronym]
    description: >
      How ACRONYM's HDF5 files name and place this gripper (for `graspfactory acronym-export` and
      `acronym-import`): its gripper/type and the pose of ACRONYM's gripper frame in ours. Grippers
      without it are exported in our frame under their own name.
    properties:
      type: {type: string}
      gripper_from_acronym:
        type: array
        minItems: 4
        maxItems: 4
        items: {type: array, minItems: 4, maxItems: 4, items: {type: number}}
