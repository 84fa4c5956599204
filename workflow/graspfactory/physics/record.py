"""Recordings (rerun): one .rrd per (object, gripper) with a sample of simulated grasps.

One recording stream per (object, gripper), its recording id derived from them; ``save()`` before
logging; log time off. The object mesh is logged static in the object's own frame under
``world/object``, whose transform follows the simulation; gripper links are boxes under
``world/hand/<link>``. Timelines: ``grasp`` (sequence: the grasp's index in the evaluated set) and
``sim_time`` (seconds since the grasp's start). The label, failure reason and phase go in a text
log per grasp, the finger force as a scalar. Provenance is sent as recording properties.
``.rrd`` bytes are not reproducible: compare recordings by content.
"""

from __future__ import annotations

import os
import uuid

import numpy as np
import rerun as rr

from ..seeds import stable_hash


def recording_id(object_id: str, gripper: str) -> str:
    return str(uuid.UUID(int=(stable_hash(f"{object_id}/{gripper}") << 64) | stable_hash(f"{gripper}/{object_id}")))


class Recorder:
    """Writes simulated grasps of one object and gripper to an .rrd file."""

    def __init__(self, path: str | os.PathLike, object_id: str, gripper: str, vertices, faces,
                 provenance: dict | None = None):
        self.rec = rr.RecordingStream("graspfactory", recording_id=recording_id(object_id, gripper),
                                      send_properties=True)
        self.rec.save(str(path))
        self.rec.set_log_time_enabled(False)
        self.rec.send_recording_name(f"{object_id} / {gripper}")
        if provenance:
            flat = {k: str(v) for k, v in provenance.items()}
            self.rec.send_property("graspfactory", rr.AnyValues(**flat))
        self.rec.log("world/object/mesh", rr.Mesh3D(vertex_positions=np.asarray(vertices, np.float32),
                                                   triangle_indices=np.asarray(faces, np.uint32)), static=True)

    def log_grasp(self, index: int, label: dict, trajectory: dict) -> None:
        rec = self.rec
        rec.set_time("grasp", sequence=int(index))
        if not trajectory:  # not simulated (a hand that started inside the table): the label alone
            rec.set_time("sim_time", duration=0.0)
            rec.log("label", rr.TextLog(", ".join(f"{k}={v}" for k, v in label.items()), level="WARN"))
            return
        names = trajectory["link_names"]
        for k, boxes in enumerate(trajectory["link_boxes"]):
            rec.set_time("sim_time", duration=0.0)
            rec.log(f"world/hand/{names[k]}/boxes", rr.Boxes3D(
                half_sizes=[b[0] for b in boxes], centers=[b[1][:3] for b in boxes],
                quaternions=[rr.Quaternion(xyzw=[b[1][4], b[1][5], b[1][6], b[1][3]]) for b in boxes]))
        text = ", ".join(f"{k}={v}" for k, v in label.items())
        rec.set_time("sim_time", duration=0.0)
        rec.log("label", rr.TextLog(text, level="INFO" if label.get("success") else "WARN"))
        # the poses over time go as columns, one call per entity (a log call per step is slow)
        def timeline(t):
            t = np.asarray(t, dtype=np.float64)
            return [rr.TimeColumn("grasp", sequence=np.full(len(t), int(index), dtype=np.int64)),
                    rr.TimeColumn("sim_time", duration=t)]

        times = np.asarray(trajectory["time"], dtype=np.float64)
        n = len(times)
        obj = np.asarray(trajectory["object"], dtype=np.float64).reshape(n, 7)
        links = np.asarray(trajectory["links"], dtype=np.float64).reshape(n, len(names), 7)
        for path, poses in [("world/object", obj)] + [(f"world/hand/{name}", links[:, k]) for k, name in enumerate(names)]:
            rec.send_columns(path, indexes=timeline(times), columns=rr.Transform3D.columns(
                translation=poses[:, :3], quaternion=poses[:, [4, 5, 6, 3]]))  # wxyz -> xyzw
        if len(trajectory["force"]):
            tf = np.asarray(trajectory["force"], dtype=np.float64).reshape(-1, 2)
            rec.send_columns("finger_force", indexes=timeline(tf[:, 0]), columns=rr.Scalars.columns(scalars=tf[:, 1]))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()


def read_recording(path: str | os.PathLike) -> dict:
    """What a recording written by :class:`Recorder` holds, read back from its .rrd (rerun's chunk
    reader): ``mesh`` (vertices, faces: the object in its own frame), ``properties`` (the
    provenance sent with it) and ``grasps``, by grasp index: ``label`` (its text), ``time`` (s),
    ``object`` and ``links`` (name -> (T, 7) poses at those times: xyz, then the quaternion
    xyzw), ``boxes`` (name -> (half sizes, centres, quaternions xyzw) in the link's frame) and
    ``force`` ((t, N) pairs). Raises :class:`~graspfactory.errors.InputError` for a file that is
    not such a recording."""
    from pathlib import Path

    from rerun.chunk import RrdReader

    from ..errors import InputError

    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such recording")
    try:
        chunks = RrdReader(p).stream().to_chunks()
    except Exception as e:
        raise InputError(f"{p}: not a rerun recording ({type(e).__name__}: {e})") from e
    out: dict = {"mesh": None, "properties": {}, "grasps": {}}

    def grasp(i: int) -> dict:
        return out["grasps"].setdefault(int(i), {"label": "", "object": [], "links": {}, "boxes": {}, "force": []})

    for chunk in chunks:
        path_ = chunk.entity_path
        rows = chunk.to_record_batch().to_pylist()
        if path_ == "/world/object/mesh":
            r = rows[0]
            out["mesh"] = (np.asarray(r["Mesh3D:vertex_positions"], dtype=np.float64).reshape(-1, 3),
                           np.asarray(r["Mesh3D:triangle_indices"], dtype=np.int64).reshape(-1, 3))
        elif path_ == "/__properties/graspfactory":
            out["properties"].update({k: _one(v) for k, v in rows[0].items() if not k.startswith("rerun.")})
        elif path_ == "/label":
            for r in rows:
                grasp(r["grasp"])["label"] = _one(r["TextLog:text"])
        elif path_ == "/finger_force":
            for r in rows:
                grasp(r["grasp"])["force"].append((r["sim_time"].total_seconds(), r["Scalars:scalars"][0]))
        elif path_.endswith("/boxes") and path_.startswith("/world/hand/"):
            name = path_.split("/")[3]
            for r in rows:
                grasp(r["grasp"])["boxes"][name] = (np.asarray(r["Boxes3D:half_sizes"], dtype=np.float64),
                                                    np.asarray(r["Boxes3D:centers"], dtype=np.float64),
                                                    np.asarray(r["Boxes3D:quaternions"], dtype=np.float64))
        elif path_ == "/world/object" or path_.startswith("/world/hand/"):
            for r in rows:
                pose = (r["sim_time"].total_seconds(), *r["Transform3D:translation"][0], *r["Transform3D:quaternion"][0])
                g = grasp(r["grasp"])
                (g["object"] if path_ == "/world/object" else g["links"].setdefault(path_.split("/")[3], [])).append(pose)
    if out["mesh"] is None:
        raise InputError(f"{p}: a rerun recording, but not one of simulated grasps (no /world/object/mesh)")
    for g in out["grasps"].values():
        obj = np.asarray(sorted(g.pop("object")), dtype=np.float64).reshape(-1, 8)
        g["time"], g["object"] = obj[:, 0], obj[:, 1:]
        g["links"] = {k: np.asarray(sorted(v), dtype=np.float64).reshape(-1, 8)[:, 1:] for k, v in g["links"].items()}
        g["force"] = np.asarray(sorted(g["force"]), dtype=np.float64).reshape(-1, 2)
    return out


def _one(value):
    """A component's single value (rerun stores each as a list of one)."""
    return value[0] if isinstance(value, list) and len(value) == 1 else value
