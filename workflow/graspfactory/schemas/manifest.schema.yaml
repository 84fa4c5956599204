$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  One row of an object manifest (TSV with a header line). `path` is relative to the manifest's folder.
type: object
additionalProperties: false
required: [object_id, path, sha256, units]
properties:
  object_id:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    description: Unique id; used in every output path, so letters, digits, '_', '.', '-' only.
  path:
    type: string
    minLength: 1
    description: Mesh file (OBJ, STL, PLY, OFF, GLB, GLTF, STEP/STP).
  sha256:
    type: string
    pattern: "^[0-9a-f]{64}$"
    description: sha256 of the file's bytes; the import stage fails loudly when the file changed.
  units:
    type: string
    pattern: "^(auto|m|cm|mm|in|[0-9]*\\.?[0-9]+(e-?[0-9]+)?)$"
    description: >
      Unit of the file's coordinates (m, cm, mm, in) or a number (metres per file unit). `auto` only
      for formats that declare their unit (STEP, GLB/GLTF are read in metres).
  source:
    type: string
    default: ""
    description: Where the mesh comes from.
  license:
    type: string
    default: ""
    description: The mesh's license.
  class:
    type: string
    default: ""
    pattern: "^([A-Za-z0-9][A-Za-z0-9_.-]*)?$"
    description: >
      Optional: the object's class (Mug, Bolt, ...), kept in the dataset (objects/class) and used by
      `acronym-export --layout classes` as the class folder. Letters, digits, '_', '.', '-'; empty
      for none (that export then puts the object in one class for all, GraspFactory).
  group:
    type: string
    default: ""
    pattern: "^([A-Za-z0-9][A-Za-z0-9_.-]*)?$"
    description: >
      Optional: the object's group (the variants of one design, near-copies of each other). The
      split draws one key per group, so a group's objects all go to one split; empty for none (the
      object draws its own key, by its id).
