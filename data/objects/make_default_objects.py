"""Build the thirteen embedded default objects with CSG (manifold3d) and write their manifest.

The parts are modelled on the paper's test objects, the pieces of a swivel caster: hanger (the
fork), bearing, top plate, wheel, base (swivel raceway), axle, elbow joint, kingpin bolt, strut,
kingpin nut, shoulder screw, axle nut and hollow cylinder. Dimensions are in millimetres, in real
proportions of a 100 mm caster (1 to 20 cm per part), non-convex where the real part is (bores,
hex heads, flanges, slots, sockets). Boolean results from manifold3d are watertight manifolds by
construction, so these exercise the repair stage's "already watertight" path; the validation
meshes in ../shared/validation exercise the remesh.

Each object is one member of a parametric family of the package (``graspfactory.parts.families``:
``DEFAULT_OBJECTS`` gives its family and dimensions), built by the same builder that
``graspfactory make-parts`` draws generated parts with; each shape is written once, there.

Run from the repository root:  python data/objects/make_default_objects.py
The output is deterministic (same manifold3d version, same bytes); the manifest records sha256.
"""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

import numpy as np
from graspfactory.parts.csg import stl_bytes
from graspfactory.parts.families import DEFAULT_OBJECTS, build_default

HERE = Path(__file__).resolve().parent


def main() -> None:
    rows = []
    for name in DEFAULT_OBJECTS:
        data, mesh = stl_bytes(build_default(name))  # bounding box centred
        path = HERE / f"{name}.stl"
        path.write_bytes(data)
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        rows.append((name, path.name, digest, "mm", "graspfactory data/objects/make_default_objects.py", "CC0-1.0"))
        print(f"{name:16s} faces {len(mesh.faces):6d}  extents mm {np.round(mesh.extents, 1)}  "
              f"body_count {mesh.body_count}  genus-ish euler {mesh.euler_number}")
    with open(HERE / "manifest.tsv", "w", newline="") as f:
        w = csv.writer(f, delimiter="\t", lineterminator="\n")
        w.writerow(("object_id", "path", "sha256", "units", "source", "license"))
        w.writerows(rows)


if __name__ == "__main__":
    main()
