"""Labels against analytic limits: Coulomb friction, the torsional friction of a flat pad, and
monotonicity. These are checks no setting can be fitted to.

Every case is one face grasp, closing along the part's x, approaching along its +z, the tool
centre point on the part's centre line, ``r`` along y from its centre of mass (the part's own
frame is centred on it). The evaluator runs its protocol unchanged; what changes is the part, its
mass, the friction and the grip force (the gripper's ``closing_force`` scaled).

**The load.** The pads must give the part, per kg, ``L(t) = a(t) - g``: ``a`` the acceleration of
the tool centre point along the hand's simulated motion (a firmly held light box; the hand follows
its targets through its drives, and the Panda's shake starts with a velocity step that the drives
turn into a jolt), averaged over 25 ms. Its part across the closing axis, ``A(t)``, is carried by
friction. About the closing axis the pads must also give the torque
``tau(t) = (I + m r^2) alpha(t) - m r L_z(t)``: the hand's angular acceleration about that axis
(the Panda turns the grasp on its side about it) and gravity's and the motion's lever arm
(``L_z`` along the approach axis).

**The capacity.** Each pad presses with ``N`` (``protocol.squeeze_force``), so friction carries
``F_max = 2 mu N`` across the pads. A uniformly pressed contact resists a twist with
``tau_max = 2 mu N k``, ``k`` the mean distance of the contact from its centre: the pad's whole
rectangle on a flat face (box, hexagonal prism across its flats), a line along the pad's length
on a cylinder or a prism's edge (``k = l / 4``). Load and twist together: the limit-surface
ellipse ``max_t (m A / F_max)^2 + (tau / tau_max)^2 <= 1`` (Howe and Cutkosky 1996, "Practical
force-motion models for sliding manipulation"). Cases whose ellipse value lies within
[1/1.25, 1.25] are counted apart: there the solver's details decide, and no physical setting
could say which way.

**Linear grid** (r = 0): box, cylinder (across its diameter, a line contact), hexagonal prism
across its flats and across its corners (edge contacts, the paper's failure case), at six masses
and frictions, and on the box two grip forces. Predicted: success where the ellipse holds.

**Rotation grid**: a long box (160 mm along y) held off its centre of mass by r = 0-60 mm. The
part is "held still" when it succeeds and turns less than ``--turn`` rad in the hand; the label
itself (success) is compared too.

**Hammer grid** (the issue's case of a heavy part held off its centre of mass): YCB's hammer
(048, 0.665 kg, ``graspa.YCB_MASS_KG``) as a uniform 40 cm bar of its handle's section, held where
GRASPA's real Panda executions held the hammer's handle: each grasp of
``../shared/validation/graspa`` on the hammer whose closing axis lies across the handle (more than
60 degrees from the mesh's long axis), its tool centre point's distance from the mesh's centre of
mass along that axis (``hammer_arms``; the centroid at uniform density: the real hammer's steel head puts its centre
of mass nearer the head, so its real lever arms were longer). Two sections: a box of the handle's 33 x 26 mm (a face
contact, the overlap of the pad and the bar's face) and a round handle of 30 mm (a line contact
across the pad's width, ``k = w / 4``); three frictions about the config's. Predicted: held still
where the ellipse holds. The real robot's outcome at each distance is kept beside the case (its
hammer is not a uniform bar, and its handle is neither section: evidence, not a prediction).

Monotonicity: along each axis of each grid (more mass, less friction, less grip force, a longer
lever arm), a grasp that fails never succeeds at the next harder step.

All cases of one part run in one call of the engine, each a trial of the part's grasp
(``run_cases``): SAPIEN gives each its own scene (``--workers`` processes), ``mujoco`` and ``mjx``
run them as the worlds of one model, so MJX compiles once per part and batch.

    python bench/validation/bench_analytic.py [--grippers franka_panda robotiq_2f85] [--turn 0.05]
        [--engine mujoco] [--workers 2] [--grids linear rotation hammer] [--graspa DIR]
        [--config my.yaml --grids rotation --name analytic_patch]   # e.g. a torsional patch

``--smoke`` (seconds, what the tests run): the Panda alone (``SMOKE``; explicit options still
win) on the grids ``SMOKE_GRID`` (the box at two masses and two frictions, the long box at two
lever arms, the hammer's bar at its nearest and farthest GRASPA distance at one friction), through
the same cases, limits and checks.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import parse, table, write_json  # noqa: E402

from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.dataset.graspa import YCB_MASS_KG, mesh_path, read_graspa  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps  # noqa: E402
from graspfactory.physics.protocol import ObjectModel  # noqa: E402
from graspfactory.physics.protocol import squeeze_force  # noqa: E402
from graspfactory.physics.robust import Trial  # noqa: E402
from graspfactory.physics.stages import protocol_for  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
MASSES = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)
FRICTIONS = (0.02, 0.05, 0.1, 0.2, 0.4, 0.8)
GRIP_SCALES = (0.5, 1.0)
BAND = 1.25  # ellipse value within [1 / BAND, BAND]: at the limit, not counted as a clear case
#: a full run's grids: the linear grid's shapes (None: every one of ``shapes()``), masses (kg),
#: frictions and grip-force scales (the box's; the other shapes at 1), and the rotation grid's
#: lever arms (m), masses (kg) and frictions
GRID = {"shapes": None, "masses": MASSES, "frictions": FRICTIONS, "grip_scales": GRIP_SCALES,
        "arms": (0.0, 0.01, 0.02, 0.04, 0.06), "rotation_masses": (0.2, 0.5, 1.0), "rotation_frictions": (0.3, 0.6, 1.0),
        "hammer_sections": ("bar", "round"), "hammer_arms": "all", "hammer_frictions": (0.3, 0.5, 0.8)}
#: --smoke's grids: the easiest and hardest corners, so that both labels and both predictions occur
SMOKE_GRID = {"shapes": ["box"], "masses": (0.1, 4.0), "frictions": (0.05, 0.8), "grip_scales": (1.0,),
              "arms": (0.0, 0.06), "rotation_masses": (1.0,), "rotation_frictions": (0.3,),
              "hammer_sections": ("bar",), "hammer_arms": "ends", "hammer_frictions": (0.5,)}
#: the hammer grid's part: YCB's hammer's mass on a uniform bar along y, long enough that the
#: farthest GRASPA grasp (181 mm from the centre of mass) has the pad on the bar; its sections
#: measured on GRASPA's hammer mesh (the handle, 50-180 mm from the centre of mass: 32-36 mm across
#: the closing axis, 25-30 mm along the approach)
HAMMER_LENGTH = 0.40
HAMMER_SECTIONS = {"bar": (0.033, 0.026), "round": (0.030, 0.030)}  # m: across the closing axis (x), along the approach (z)
DEFAULT_GRASPA = REPO.parent / "shared" / "validation" / "graspa"
#: the columns of an :func:`agreement`
AGREEMENT = ("cases", "agree", "clear_cases", "agree_clear", "held_but_predicted_to_slip", "dropped_but_predicted_to_hold")
#: what --smoke changes in the options (explicit options still win)
SMOKE = {"grippers": ["franka_panda"]}


def shapes() -> dict[str, tuple[trimesh.Trimesh, float]]:
    """Each part (centred on its centre of mass) and the width the grasp closes to."""
    hex_r = 0.02 / np.cos(np.pi / 6)  # 40 mm across the flats
    flats = trimesh.creation.cylinder(radius=hex_r, height=0.05, sections=6)
    flats.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 6, [0, 0, 1]))  # a flat faces +x
    corners = trimesh.creation.cylinder(radius=hex_r, height=0.05, sections=6)  # a corner points along +x
    return {
        "box": (trimesh.creation.box((0.04, 0.06, 0.05)), 0.04),
        "cylinder": (trimesh.creation.cylinder(radius=0.02, height=0.05, sections=64), 0.04),
        "hex_flats": (flats, 0.04),
        "hex_corners": (corners, 2 * hex_r),
    }


def part(mesh: trimesh.Trimesh, mass: float) -> ObjectModel:
    m = mesh.copy()
    m.apply_translation(-m.center_mass)
    return ObjectModel([m.vertices], float(mass), float(m.volume), np.zeros(3), m.vertices, m.faces)


def grasp(gripper, width: float, r: float) -> np.ndarray:
    """object_from_gripper: closing along x, approach along +z, TCP at (0, r, 0)."""
    T = np.eye(4)
    T[:3, 3] = np.array([0.0, r, 0.0]) - float(gripper.tcp_z(width)) * T[:3, 2]
    return T


def hand_motion(gripper, params: dict, protocol: dict, window: float = 0.025) -> dict[str, np.ndarray]:
    """What the held part must follow, per step after closing (see the module docstring): the
    load per kg at the tool centre point across the closing axis ``A``, and its parts along the
    hand's y ``L_y`` and along the approach axis ``L_z`` (m/s^2), the angular velocity ``omega``
    (rad/s) and acceleration ``alpha`` (rad/s^2) about the closing axis, each averaged over
    ``window`` s (a load that lasts a few milliseconds moves a slipping part by microns)."""
    mesh, width = shapes()["box"]
    o = simulate(part(mesh, 0.2), gripper, grasp(gripper, width, 0.0), width, dict(params, friction=1.0), protocol,
                 keep_trajectory=True)
    tr = o.trajectory
    dt = float(np.median(np.diff(tr["time"])))  # the engine's step
    palm = tr["links"][:, tr["link_names"].index("palm")]
    rot = Rotation.from_quat(palm[:, 3:7], scalar_first=True).as_matrix()  # SAPIEN's quaternions are wxyz
    tcp = palm[:, :3] + rot[:, :, 2] * float(gripper.tcp_z(width))
    k = max(1, int(round(window / dt)))

    def smooth(x):
        return np.stack([np.convolve(x[:, i], np.ones(k) / k, mode="same") for i in range(x.shape[1])], axis=1)

    acc = smooth(np.diff(tcp, 2, axis=0) / dt**2)
    rel = np.einsum("nij,nkj->nik", rot[1:], rot[:-1])  # R_{k+1} R_k^T
    omega = Rotation.from_matrix(rel).as_rotvec() / dt  # world frame, rad/s
    alpha = smooth(np.diff(omega, axis=0) / dt)
    omega = smooth(omega[1:])
    x, y, z = rot[1:-1, :, 0], rot[1:-1, :, 1], rot[1:-1, :, 2]
    load = acc - np.array([0.0, 0.0, -params["gravity"]])
    across = np.linalg.norm(load - np.sum(load * x, axis=1, keepdims=True) * x, axis=1)
    held = tr["phase"][1:-1] >= 1  # gravity on: after closing
    return {"A": across[held], "L_y": np.sum(load * y, axis=1)[held], "L_z": np.sum(load * z, axis=1)[held],
            "omega": np.sum(omega * x, axis=1)[held], "alpha": np.sum(alpha * x, axis=1)[held],
            "phase": tr["phase"][1:-1][held]}


def limit_surface(motion: dict, mass: float, r: float, inertia: float, f_max: float, t_max: float) -> float:
    """max over the motion of sqrt((m A_r / F_max)^2 + (tau / tau_max)^2): at most 1 when the pads
    hold the part still. The part's centre of mass lies ``r`` from the tool centre point along the
    hand's -y (``grasp``'s TCP at +r), so as the hand turns about the closing axis it follows the
    TCP's load plus ``alpha x r`` (``-alpha r`` along z) and the centripetal ``omega^2 r`` (along
    +y): ``A_r`` is that load's part across the closing axis, and the torque about the closing axis
    ``tau = I alpha + m (r_vec x load_r)_x = (I + m r^2) alpha - m r L_z``."""
    a_r = np.hypot(motion["L_y"] + motion["omega"] ** 2 * r, motion["L_z"] - motion["alpha"] * r)
    tau = (inertia + mass * r * r) * motion["alpha"] - mass * r * motion["L_z"]
    return float(np.max(np.hypot(mass * a_r / f_max, tau / t_max)))


def twist_lever(gripper, contact: str, height: float | None = None) -> float:
    """Mean distance (m) of a uniformly pressed contact from its centre: the pad's rectangle on a
    flat face (``"face"``; where the part's face is ``height`` along the approach and shorter than
    the pad, their overlap), a line along the pad's length on a cylinder or an edge (``"line"``),
    a line across the pad's width on a bar lying across it (``"line_across"``)."""
    w, length = gripper.spec["pad"]["width"], gripper.spec["pad"]["length"]
    if contact == "line":
        return length / 4
    if contact == "line_across":
        return w / 4
    if height is not None:
        length = min(length, height)
    u = (np.arange(200) + 0.5) / 200 - 0.5
    y, z = np.meshgrid(u * w, u * length)
    return float(np.mean(np.hypot(y, z)))


CONTACT = {"box": "face", "cylinder": "line", "hex_flats": "face", "hex_corners": "line", "long_box": "face"}


def hammer_arms(root: Path) -> list[dict]:
    """GRASPA's real Panda grasps of the hammer across its handle (closing axis more than 60
    degrees from the mesh's long axis), nearest first: each one's tool centre point's distance
    (m) from the mesh's centroid (its centre of mass at uniform density) along that axis, and
    whether the real robot lifted it."""
    root = Path(root)
    if not (root / "runs").is_dir():
        raise SystemExit(f"bench_analytic: the hammer grid reads GRASPA's executions, and {root / 'runs'} "
                         "is not there (--graspa DIR, or --grids linear rotation)")
    g = read_graspa(root)
    mesh = trimesh.load(mesh_path(root, "hammer"), force="mesh")
    centre = mesh.center_mass
    axis = np.linalg.eigh(np.cov((mesh.vertices - centre).T))[1][:, -1]
    panda = load_gripper(REPO / "data" / "grippers" / "franka_panda")
    out = []
    for i in np.flatnonzero(g.object_name == "hammer"):
        T = g.object_from_gripper[i]
        if abs(T[:3, 0] @ axis) > np.cos(np.deg2rad(60)):
            continue  # closing along the handle (the head's thickness), not across it
        tcp = T[:3, 3] + T[:3, 2] * float(panda.tcp_z(panda.max_width))
        out.append({"arm": float(abs((tcp - centre) @ axis)), "lifted": bool(g.grasped[i]),
                    "planner": str(g.planner[i]), "layout": int(g.layout[i]), "grasp": str(g.grasp_name[i])})
    return sorted(out, key=lambda x: x["arm"])


def hammer_part(section: str) -> trimesh.Trimesh:
    """The hammer grid's bar, its long axis along y, centred on its centre of mass."""
    across, along = HAMMER_SECTIONS[section]
    if section == "bar":
        return trimesh.creation.box((across, HAMMER_LENGTH, along))
    bar = trimesh.creation.cylinder(radius=across / 2, height=HAMMER_LENGTH, sections=64)
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # axis along y
    return bar


def judged(limit: float, o, turn: float | None = None) -> dict:
    """A case's prediction from its limit-surface value and its outcome ``o``: the fields every
    grid's row shares, with ``still`` (succeeded, turned less than ``turn`` rad) where ``turn`` is
    given (the grids held off the centre of mass)."""
    row = {"limit_surface": limit, "predicted": bool(limit <= 1.0), "clear": bool(limit < 1 / BAND or limit > BAND),
           "success": bool(o.success)}
    if turn is not None:
        row["still"] = bool(o.success and o.slip_rotation < turn)
    return {**row, "failure": o.failure, "turn_rad": o.slip_rotation}


def agreement(rows: list[dict], key: str) -> dict:
    """How often ``key`` (``success`` or ``still``) is as predicted, over every case and over the
    clear ones, and the clear misses each way."""
    if not rows:
        return {"cases": 0}
    clear = [x for x in rows if x["clear"]]
    return {"cases": len(rows), "agree": float(np.mean([x["predicted"] == x[key] for x in rows])),
            "clear_cases": len(clear),
            "agree_clear": float(np.mean([x["predicted"] == x[key] for x in clear])) if clear else None,
            "held_but_predicted_to_slip": sum(x[key] and not x["predicted"] for x in clear),
            "dropped_but_predicted_to_hold": sum(x["predicted"] and not x[key] for x in clear)}


def hammer_section(rows: list[dict], section: str) -> dict:
    """One section's hammer cases: ``agreement`` of "held still" with the prediction, and how many
    were predicted to hold still, held still, and succeeded (a bar that turns but stays between the
    pads succeeds), and the least and most it turned (rad)."""
    x = [r for r in rows if r["shape"] == "hammer_" + section]
    turns = [r["turn_rad"] for r in x]
    return {**agreement(x, "still"), "predicted_still": sum(r["predicted"] for r in x), "still": sum(r["still"] for r in x),
            "successes": sum(r["success"] for r in x), "turned_successes": sum(r["success"] and not r["still"] for r in x),
            "turned": sum(not r["still"] for r in x),
            "turn_min_rad": min(turns) if turns else None, "turn_max_rad": max(turns) if turns else None}


def inertia_about_closing_axis(mesh: trimesh.Trimesh, mass: float) -> float:
    """kg m^2 about the part's x axis through its centre of mass, at uniform density."""
    return float(mesh.moment_inertia[0, 0] * mass / mesh.mass)


def scaled(gripper, s: float):
    spec = dict(gripper.spec, closing_force=float(gripper.spec["closing_force"]) * s)
    return replace(gripper, spec=spec)


def simulate(obj, gripper, T, width, params, protocol, keep_trajectory=False):
    """One grasp in ``evaluate.engine`` (``protocol`` is the params' own for the gripper)."""
    return evaluate_grasps(obj, gripper, np.asarray(T)[None], np.array([float(width)]), params,
                           keep_trajectory=keep_trajectory)[0]


def run_cases(gripper, params, mesh, width, cases, workers: int = 1):
    """Every case of one part, ``cases`` of (mass, friction, grip scale, lever arm), in one call
    of ``evaluate.engine``: the part built at 1 kg and friction 1, each case a trial that scales
    them to its own (exactly: the scales are the values) and the grip force by its scale, so that
    a batched engine runs them as the worlds of one model (MJX: one compile per part)."""
    trials = [Trial(friction_scale=float(mu), mass_scale=float(mass), force_scale=float(s)) for mass, mu, s, _ in cases]
    poses = np.stack([grasp(gripper, width, r) for *_, r in cases])
    return evaluate_grasps(part(mesh, 1.0), gripper, poses, np.full(len(cases), float(width)),
                           dict(params, friction=1.0), workers=workers, trials=trials)


def monotone_violations(rows: list[dict], axes: dict[str, bool], key: str) -> list[dict]:
    """Pairs of cases one step apart along an axis where the harder one succeeds and the easier
    fails. ``axes``: name -> True when a larger value is harder."""
    out = []
    names = list(axes)
    index = {tuple(r[a] for a in names) + (r["shape"],): r for r in rows}
    for r in rows:
        for a, larger_harder in axes.items():
            values = sorted({x[a] for x in rows if x["shape"] == r["shape"]})
            i = values.index(r[a])
            j = i + 1 if larger_harder else i - 1
            if not 0 <= j < len(values):
                continue
            harder = index.get(tuple(values[j] if b == a else r[b] for b in names) + (r["shape"],))
            if harder is not None and harder[key] and not r[key]:
                out.append({"axis": a, "easier": {b: r[b] for b in names}, "harder": {b: harder[b] for b in names},
                            "shape": r["shape"]})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grippers", nargs="+", default=["franka_panda", "robotiq_2f85"])
    ap.add_argument("--turn", type=float, default=0.05, help="rad of turn in the hand that is no longer 'still'")
    ap.add_argument("--config", help="config file (its evaluate section), e.g. to set patch_radius or pcm")
    ap.add_argument("--grids", nargs="+", default=["linear", "rotation"], choices=["linear", "rotation", "hammer"],
                    help="hammer: reads GRASPA's executions (--graspa)")
    ap.add_argument("--graspa", default=str(DEFAULT_GRASPA), help="GRASPA's folder (the hammer grid's distances)")
    ap.add_argument("--engine", default=None, choices=["sapien", "mujoco", "mjx"], help="evaluate.engine (default: the config's)")
    ap.add_argument("--workers", type=int, default=1, help="SAPIEN's processes (the labels do not depend on them)")
    ap.add_argument("--name", default="analytic", help="bench/results/NAME.json")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    grids = SMOKE_GRID if args.smoke else GRID
    params = (load_config(args.config) if args.config else load_config())["evaluate"]
    if args.engine:
        params["engine"] = args.engine
    result = {"params": params, "turn_threshold_rad": args.turn, "band": BAND, "grippers": {}}
    real = []
    if "hammer" in args.grids:
        real = hammer_arms(Path(args.graspa))
        if not real:
            raise SystemExit(f"bench_analytic: no grasp across the hammer's handle in {args.graspa}")
        if grids["hammer_arms"] == "ends":
            real = [real[0], real[-1]] if len(real) > 1 else real
        result["hammer"] = {"mass_kg": YCB_MASS_KG["hammer"], "length_m": HAMMER_LENGTH,
                            "frictions": list(grids["hammer_frictions"]),
                            "sections_m": {k: list(v) for k, v in HAMMER_SECTIONS.items()
                                           if k in grids["hammer_sections"]}, "graspa": real}
    for gname in args.grippers:
        gripper = load_gripper(REPO / "data" / "grippers" / gname)
        protocol = protocol_for(params, gripper)
        motion = hand_motion(gripper, params, protocol)
        per_phase = {int(ph): float(motion["A"][motion["phase"] == ph].max()) for ph in np.unique(motion["phase"])}
        open_clear = 2 * params["open_clearance"]
        linear = []
        for name, (mesh, width) in (shapes().items() if "linear" in args.grids else ()):
            if grids["shapes"] is not None and name not in grids["shapes"]:
                continue
            grid = list(itertools.product(grids["masses"], grids["frictions"],
                                          grids["grip_scales"] if name == "box" else (1.0,)))
            k = twist_lever(gripper, CONTACT[name])
            outcomes = run_cases(gripper, params, mesh, width, [(m, mu, s, 0.0) for m, mu, s in grid], args.workers)
            for (mass, mu, s), o in zip(grid, outcomes):
                n = squeeze_force(scaled(gripper, s), width, min(width + open_clear, gripper.max_width))
                limit = limit_surface(motion, mass, 0.0, inertia_about_closing_axis(mesh, mass), 2 * mu * n,
                                      2 * mu * n * k)
                linear.append({"shape": name, "mass": mass, "friction": mu, "grip_scale": s, "squeeze_n": n,
                               **judged(limit, o)})
            print(f"  {gname} {name}: done", file=sys.stderr)
        long_box = trimesh.creation.box((0.04, 0.16, 0.05))
        rotation = []
        arms = grids["arms"] if "rotation" in args.grids else ()
        k = twist_lever(gripper, CONTACT["long_box"])
        grid = list(itertools.product(arms, grids["rotation_masses"], grids["rotation_frictions"]))
        outcomes = run_cases(gripper, params, long_box, 0.04, [(m, mu, 1.0, r) for r, m, mu in grid], args.workers) if grid else []
        for (r, mass, mu), o in zip(grid, outcomes):
            n = squeeze_force(gripper, 0.04, min(0.04 + open_clear, gripper.max_width))
            limit = limit_surface(motion, mass, r, inertia_about_closing_axis(long_box, mass), 2 * mu * n, 2 * mu * n * k)
            rotation.append({"shape": "long_box", "lever_arm": r, "mass": mass, "friction": mu, "squeeze_n": n,
                             **judged(limit, o, args.turn)})
        if grid:
            print(f"  {gname} rotation: done", file=sys.stderr)
        hammer = []
        mass = YCB_MASS_KG["hammer"]
        for section in (grids["hammer_sections"] if real else ()):
            bar = hammer_part(section)
            width = HAMMER_SECTIONS[section][0]
            k = (twist_lever(gripper, "face", height=HAMMER_SECTIONS[section][1]) if section == "bar"
                 else twist_lever(gripper, "line_across"))
            grid = list(itertools.product(real, grids["hammer_frictions"]))
            outcomes = run_cases(gripper, params, bar, width, [(mass, mu, 1.0, x["arm"]) for x, mu in grid], args.workers)
            n = squeeze_force(gripper, width, min(width + open_clear, gripper.max_width))
            for (x, mu), o in zip(grid, outcomes):
                limit = limit_surface(motion, mass, x["arm"], inertia_about_closing_axis(bar, mass), 2 * mu * n,
                                      2 * mu * n * k)
                hammer.append({"shape": "hammer_" + section, "lever_arm": x["arm"], "friction": mu, "squeeze_n": n,
                               "twist_lever_m": k, **judged(limit, o, args.turn), "real_lifted": x["lifted"]})
        if real:
            print(f"  {gname} hammer: done", file=sys.stderr)

        by_shape = {s: agreement([x for x in linear if x["shape"] == s], "success") for s in shapes()}
        summary = {
            "load_across_per_kg_m_s2": float(motion["A"].max()), "load_across_per_kg_by_phase": per_phase,
            "alpha_max_rad_s2": float(np.abs(motion["alpha"]).max()),
            "twist_lever_m": {c: twist_lever(gripper, c) for c in ("face", "line")},
            "linear": agreement(linear, "success"), "linear_by_shape": by_shape,
            "rotation_label": agreement(rotation, "success"), "rotation_still": agreement(rotation, "still"),
            "hammer_still": agreement(hammer, "still"),
            "hammer_still_by_section": {s: hammer_section(hammer, s) for s in grids["hammer_sections"] if real},
            "monotonicity_violations": {
                "linear": monotone_violations(linear, {"mass": True, "friction": False, "grip_scale": False}, "success"),
                "rotation": monotone_violations(rotation, {"lever_arm": True, "mass": True, "friction": False}, "success"),
                "rotation_still": monotone_violations(rotation, {"lever_arm": True, "mass": True, "friction": False},
                                                      "still"),
                "hammer_still": monotone_violations(hammer, {"lever_arm": True, "friction": False}, "still")},
        }
        result["grippers"][gname] = {"summary": summary, "linear": linear, "rotation": rotation, "hammer": hammer}
        rows = [{"grid": "linear " + s, **{k: v for k, v in a.items()}} for s, a in by_shape.items() if a["cases"]]
        rows += [{"grid": "linear (all)", **summary["linear"]}, {"grid": "rotation: label", **summary["rotation_label"]},
                 {"grid": "rotation: held still", **summary["rotation_still"]}]
        rows += [{"grid": f"hammer {s}: held still", **{k: a[k] for k in a if k in AGREEMENT}}
                 for s, a in summary["hammer_still_by_section"].items()]
        print(f"\n{gname}: pads carry up to {motion['A'].max():.2f} m/s^2 per kg (by phase: "
              + ", ".join(f"{k}: {v:.1f}" for k, v in per_phase.items())
              + f"), the hand turns at up to {np.abs(motion['alpha']).max():.1f} rad/s^2 about the closing axis; "
              f"twist lever {twist_lever(gripper, 'face') * 1000:.2f} mm (face), {twist_lever(gripper, 'line') * 1000:.2f} mm (line)")
        print(table(rows, ["grid", *AGREEMENT]))
        for k, v in summary["monotonicity_violations"].items():
            print(f"monotonicity violations ({k}): {len(v)}")
        if rotation:
            print(table([{k: (round(v, 4) if isinstance(v, float) else v) for k, v in x.items() if k != "shape"}
                         for x in rotation], ["lever_arm", "mass", "friction", "limit_surface", "success", "still",
                                             "turn_rad", "failure"]))
        if hammer:
            print(table([{k: (round(v, 4) if isinstance(v, float) else v) for k, v in x.items()} for x in hammer],
                        ["shape", "lever_arm", "friction", "limit_surface", "predicted", "success", "still", "turn_rad",
                         "failure", "real_lifted"]))
    path = write_json(args.name, result, args)
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
