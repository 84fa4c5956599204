"""The MJX engine (MuJoCo XLA, on JAX): the model and batch of the ``mujoco`` engine, stepped by MJX.

The same model (``mujoco.model_xml``, built without MuJoCo sensors: MJX's JAX implementation has
no contact sensors with body or subtree matching) and the same worlds (``mujoco.setup``): each
trial of each grasp is one world, with its own palm offset, object mass and inertia, geom
friction and finger force range. Those per-world model fields, and the constants MuJoCo derives
from them (``mj_setConst``: the bodies' and dofs' inverse weights, subtree masses, ``dof_M0``),
are taken from a ``mujoco.batch.Batch`` set up exactly as the ``mujoco`` engine sets up its own,
so both engines step the same per-world models; MJX steps them batched with ``jax.vmap`` over
those fields only. The object's gravity compensation, switched when closing ends, is an input of
the compiled chunk, not a recompilation.

Every world of the batch is stepped in every chunk (a fixed batch shape, so the chunk is compiled
once per model and batch size); worlds whose label is known keep stepping and are ignored. One
jitted function runs a chunk: ``jax.lax.scan`` over its ``check_every`` steps, returning each
step's object speed, spin and finiteness and the observations at its last step, which this
module computes from MJX's data (the ``mujoco`` engine reads them from MuJoCo's sensors):

- per finger (``left_finger``/``right_finger``, or the 2F-85's ``left_pad``/``right_pad``, by
  ``geom_bodyid``): whether any active contact (``dist < 0``) with an object geom exists;
- the fingers' total force: the sum over the two fingers of the norm of each finger's net
  contact force on the object (the world-frame contact forces summed per finger), as the
  ``mujoco`` engine's ``netforce`` contact sensors give it;
- the deepest (most negative) ``dist`` of any hand-object contact (0 with none), and whether any
  exists;
- the driven finger joints' positions and velocities, the palm's and the object's world poses,
  the object's centre of mass and its velocity, and its angular velocity.

Which state these describe: after ``mjx.step``, as after ``mj_step``, the positions, contacts,
forces and velocities in the data (``xpos``, ``contact``, ``efc_force``, ``cvel``) are those of
the state at the start of the step, computed before it was integrated; MuJoCo's sensors, which
the ``mujoco`` engine reads, describe the same state. So this engine reads them there, and takes
the finger joints' positions and velocities from the state before the chunk's last step too
(``qpos``/``qvel`` after the step are already the next state): every observation is of the
state at the start of the last substep, as in the ``mujoco`` engine. The per-step speed and spin
are likewise the state at the start of each step (``cvel`` of the object, at its centre of mass).

Precision: float64 (``jax.enable_x64``, scoped to this engine's calls: other JAX code in the
process keeps its own setting). MuJoCo's C engine computes in double; in float32, MJX's labels
on the tests' boxes still agree, but closed widths differ by up to a few tenths of a millimetre
(the stiff drives and contacts amplify rounding) against about 1e-5 m in float64 (measured in
``tests/unit/test_mjx.py``). The labels that remain differ from the ``mujoco`` engine's where
the two collide differently: MuJoCo C's mesh collisions (``multiccd``) and MJX's convex
collider give a pad's face different contact points, and the solvers differ in details
(MJX's Newton solver has no sparse path or noslip), so borderline grasps can go either way.

Settings: ``evaluate.mjx.impl`` ("jax", the default, or "warp" where warp-lang is installed,
passed to ``mjx.put_model``) and ``evaluate.mjx.device`` (a JAX platform, e.g. "cpu" or "gpu",
optionally "gpu:1"; None: JAX's default device). The model's numerical settings are
``evaluate.mujoco``'s, the same model as the C engine's.

Compiled chunk functions are cached per process, keyed by the model's structure and sizes and
the batch size; :data:`last_timing` gives the last call's compile and run times (for benches).
"""

from __future__ import annotations

import time

import numpy as np

from ...grippers import Gripper
from ..protocol import BatchRun, Check, ObjectModel, Outcome
from .mujoco import _poses, model_xml, settings, setup

#: the last simulate_batch call's times (s): compile_s (compiling, 0 when cached), run_s (the
#: rest: setup, stepping and the protocol), n (worlds), steps (the steps run per world)
last_timing: dict = {}

#: float64 (see the module docstring); module-level so that a bench can compare float32
FLOAT64 = True

_COMPILED: dict = {}


def mjx_settings(params: dict) -> dict:
    return {"impl": "jax", "device": None, **(params.get("mjx") or {})}


def _device(name):
    """The JAX device ``evaluate.mjx.device`` names (platform or platform:index), or None."""
    import jax

    if name is None:
        return None
    platform, _, index = str(name).partition(":")
    try:
        devices = jax.devices(platform)
    except RuntimeError as e:
        raise ValueError(f"engine mjx: evaluate.mjx.device {name!r}: JAX has no such device ({e})") from None
    i = int(index) if index else 0
    if i >= len(devices):
        raise ValueError(f"engine mjx: evaluate.mjx.device {name!r}: JAX has {len(devices)} {platform} device(s)")
    return devices[i]


def _impl(name: str) -> str:
    impl = str(name or "jax").lower()
    if impl not in ("jax", "warp"):
        raise ValueError(f"engine mjx: evaluate.mjx.impl {name!r} is not one of jax, warp")
    if impl == "warp":
        from mujoco.mjx import warp as mjx_warp

        if not getattr(mjx_warp, "WARP_INSTALLED", False):
            raise ValueError("engine mjx: evaluate.mjx.impl 'warp' needs warp-lang (and mujoco-warp), which is not "
                             "installed; use impl 'jax'")
    return impl


def _per_world(st) -> dict[str, np.ndarray]:
    """The per-world model fields, (n, ...), as the ``mujoco`` engine's batch has them after
    ``set_const`` (the fields it sets and the constants MuJoCo derives from them)."""
    from mujoco.batch import MODEL_FIELDS, Batch

    m, lay, n = st.model, st.layout, st.n
    batch = Batch(m, n, nthread=1)
    batch.expand("body_pos")[:, lay.palm_body] = st.palm_pos
    mass, inertia = batch.expand("body_mass"), batch.expand("body_inertia")
    mass[:, lay.obj_body] = m.body_mass[lay.obj_body] * st.mass_scale
    inertia[:, lay.obj_body] = m.body_inertia[lay.obj_body] * st.mass_scale[:, None]
    batch.expand("geom_friction")[:] = st.geom_friction()
    forcerange = batch.expand("actuator_forcerange")
    for a in lay.finger_act:
        forcerange[:, a] = np.stack([-st.limit, st.limit], axis=1)
    batch.expand("body_gravcomp")[:, lay.obj_body] = 1.0
    batch.set_const()
    out = {}
    for f in MODEL_FIELDS:
        v = batch.expanded(f)
        if v is not None:
            if f.startswith("opt."):
                raise ValueError(f"engine mjx: the batch made option {f} per world, which this engine cannot batch")
            out[f] = np.array(v)
    return out


def _setup(obj, gripper, poses, widths, params, trials):
    """``mujoco.setup`` without sensors (MJX rejects the contact sensors)."""
    import mujoco

    try:
        return setup(obj, gripper, poses, widths, params, trials, sensors=False)
    except KeyError:
        # a Layout that indexes the sensors it expects: lay the worlds out on the model with
        # sensors, then compile it without them (sensors come last and move no other index)
        st = setup(obj, gripper, poses, widths, params, trials, sensors=True)
        st.model = mujoco.MjModel.from_xml_string(model_xml(obj, gripper, params, sensors=False))
        return st


def _put_model(m, impl: str, device):
    from mujoco import mjx

    try:
        return mjx.put_model(m, device=device, impl=impl)
    except NotImplementedError as e:
        raise ValueError(f"engine mjx: MJX ({impl}) cannot step this model: {e}") from e


class _Static:
    """Model indices the compiled functions use (numpy, so they are constants in the trace)."""

    def __init__(self, m, lay, gripper: Gripper):
        import mujoco

        self.obj = lay.obj_body
        self.palm = lay.palm_body
        pads = ("left_pad", "right_pad") if lay.four_bar else ("left_finger", "right_finger")
        self.pads = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, p) for p in pads]
        self.geom_body = np.asarray(m.geom_bodyid, dtype=np.int32)
        # hand bodies: the palm's subtree
        hand = np.zeros(m.nbody, dtype=bool)
        for b in range(m.nbody):
            a = b
            while a > 0 and a != self.palm:
                a = int(m.body_parentid[a])
            hand[b] = a == self.palm
        self.hand_body = hand
        self.qadr = np.array([lay.qadr[f] for f in lay.fingers])
        jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f) for f in lay.fingers]
        self.dadr = np.array([int(m.jnt_dofadr[j]) for j in jid])
        # bodies whose poses come back every step (trajectories): the object, palm, pads
        self.shown = np.array([self.obj, self.palm] + self.pads)


def _contacts(m, d, s: _Static):
    """Per contact: active hand-object (bool), dist, the two bodies and the world-frame force on
    the object."""
    import jax.numpy as jnp
    from mujoco.mjx._src import support

    c = d._impl.contact
    ncon = c.dist.shape[0]
    body = jnp.asarray(s.geom_body)[c.geom]  # (ncon, 2)
    hand = jnp.asarray(s.hand_body)[body]
    is_obj = body == s.obj
    hand_obj = (hand[:, 0] & is_obj[:, 1]) | (hand[:, 1] & is_obj[:, 0])
    active = (c.dist < 0) & hand_obj
    force = jnp.zeros((ncon, 3), dtype=c.dist.dtype)
    for dim in sorted(set(np.asarray(c.dim).tolist())):
        f, idx = support.contact_force_dim(m, d, int(dim))
        if len(idx):
            # contact frame -> world; the normal points from geom 1 to geom 2, and the force in
            # the frame is the one geom 2 receives
            world = jnp.einsum("ki,kij->kj", f[:, :3], c.frame[idx].reshape(-1, 3, 3))
            force = force.at[idx].set(world)
    on_obj = jnp.where(is_obj[:, 1:2], force, -force)
    return active, c.dist, body, on_obj


def _observe(m, d, q, qd, s: _Static):
    """The check's observations (see the module docstring) from the data after a step and the
    finger joints' state before it."""
    import jax.numpy as jnp

    active, dist, body, force = _contacts(m, d, s)
    touching, net = [], []
    for p in s.pads:
        on = active & ((body[:, 0] == p) | (body[:, 1] == p))
        touching.append(jnp.any(on))
        net.append(jnp.linalg.norm(jnp.sum(jnp.where(on[:, None], force, 0.0), axis=0)))
    return {
        "touching": jnp.stack(touching),
        "force": net[0] + net[1],
        "deepest": jnp.min(jnp.where(active, dist, 0.0)),
        "any_contact": jnp.any(active),
        "finger_q": q[s.qadr],
        "finger_qd": qd[s.dadr],
        "palm_pos": d.xpos[s.palm], "palm_quat": d.xquat[s.palm],
        "obj_pos": d.xpos[s.obj], "obj_quat": d.xquat[s.obj],
        "com": d.xipos[s.obj],
        "com_vel": d.cvel[s.obj, 3:],  # the object is its own root: cvel is at its centre of mass
    }


def _motion(d, s: _Static):
    import jax.numpy as jnp

    v = d.cvel[s.obj]
    finite = jnp.all(jnp.isfinite(d.qpos)) & jnp.all(jnp.isfinite(d.qvel)) & jnp.all(jnp.isfinite(v))
    return jnp.linalg.norm(v[3:]), jnp.linalg.norm(v[:3]), finite, d.xpos[s.shown], d.xquat[s.shown]


def _functions(s: _Static):
    """The batched initial check and chunk (not yet jitted)."""
    import jax
    import jax.numpy as jnp
    from mujoco import mjx

    def world_model(base, fields, gravcomp):
        return base.replace(**fields, body_gravcomp=gravcomp)

    def initial(base, fields, gravcomp, d):
        def one(fields, gravcomp, d):
            m = world_model(base, fields, gravcomp)
            d = mjx.collision(m, mjx.kinematics(m, d))
            active, dist, _, _ = _contacts_geometry(m, d, s)
            return jnp.min(jnp.where(active, dist, jnp.inf)), jnp.any(active)

        return jax.vmap(one)(fields, gravcomp, d)

    def chunk(base, fields, gravcomp, d, ctrl):
        def one(fields, gravcomp, d, ctrl):
            m = world_model(base, fields, gravcomp)

            def body(d, u):
                d = mjx.step(m, d.replace(ctrl=u))
                return d, _motion(d, s)

            d, head = jax.lax.scan(body, d, ctrl[:-1])
            q, qd = d.qpos, d.qvel
            d = mjx.step(m, d.replace(ctrl=ctrl[-1]))
            last = _motion(d, s)
            per_step = jax.tree_util.tree_map(lambda h, x: jnp.concatenate([h, x[None]]), head, last)
            return d, per_step, _observe(m, d, q, qd, s)

        return jax.vmap(one)(fields, gravcomp, d, ctrl)

    return initial, chunk


def _contacts_geometry(m, d, s: _Static):
    """Active hand-object contacts and their dist, without forces (before any solve)."""
    import jax.numpy as jnp

    c = d._impl.contact
    body = jnp.asarray(s.geom_body)[c.geom]
    hand = jnp.asarray(s.hand_body)[body]
    is_obj = body == s.obj
    active = (c.dist < 0) & ((hand[:, 0] & is_obj[:, 1]) | (hand[:, 1] & is_obj[:, 0]))
    return active, c.dist, body, None


def _compiled(kind: str, fn, args, key_extra) -> tuple[object, float]:
    """``fn`` jitted and compiled for ``args``, from the cache where it is there: (compiled,
    seconds spent compiling)."""
    import jax

    leaves, tree = jax.tree_util.tree_flatten(args)
    key = (kind, tree, tuple((np.shape(x), str(getattr(x, "dtype", type(x)))) for x in leaves), key_extra)
    if key in _COMPILED:
        return _COMPILED[key], 0.0
    t0 = time.perf_counter()
    compiled = jax.jit(fn).lower(*args).compile()
    _COMPILED[key] = compiled
    return compiled, time.perf_counter() - t0


def simulate_batch(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                   protocol: dict, trials: list | None = None, workers: int = 1,
                   keep_trajectory: bool = False) -> list[Outcome]:
    """Every grasp (each in its trial, :class:`~..robust.Trial`; nominal without) as one world of
    one batch, as ``mujoco.simulate_batch``; the outcomes do not depend on the batch. ``workers``
    is not used (XLA runs its own threads). ``keep_trajectory`` also returns each world's states
    (for recordings), as the ``mujoco`` engine does."""
    import jax

    n = len(poses)
    if n == 0:
        return []
    ms = mjx_settings(params)
    impl, device = _impl(ms["impl"]), _device(ms["device"])
    with jax.enable_x64(bool(FLOAT64)):
        return _simulate(obj, gripper, np.asarray(poses), np.asarray(widths), params, protocol, trials, impl, device,
                         keep_trajectory)


def _simulate(obj, gripper, poses, widths, params, protocol, trials, impl, device, keep) -> list[Outcome]:
    import jax
    import jax.numpy as jnp
    from mujoco import mjx

    t_start = time.perf_counter()
    compile_s = 0.0
    n = len(poses)
    mj = settings(params)
    dt, every = float(mj["dt"]), int(mj["check_every"])
    st = _setup(obj, gripper, poses, widths, params, trials)
    m, lay = st.model, st.layout
    s = _Static(m, lay, gripper)
    base = _put_model(m, impl, device)
    real = jnp.float64 if FLOAT64 else jnp.float32
    put = (lambda x: jax.device_put(x, device)) if device is not None else jnp.asarray
    fields = {}
    for f, v in _per_world(st).items():
        if f == "body_gravcomp" or not hasattr(base, f):  # gravcomp: the chunk's input
            continue
        template = getattr(base, f)
        if not isinstance(template, jax.Array):
            raise ValueError(f"engine mjx: the field {f} differs per world but is static in MJX's model")
        fields[f] = put(np.asarray(v).astype(template.dtype))
    gravcomp = np.repeat(np.asarray(m.body_gravcomp, dtype=np.float64)[None], n, axis=0)
    gravcomp[:, lay.obj_body] = 1.0
    d0 = mjx.make_data(base, device=device, impl=impl)
    ctrl0 = np.zeros((n, m.nu))
    ctrl0[:, lay.finger_act] = st.start_q
    qpos, ctrl0 = put(st.qpos.astype(real)), put(ctrl0.astype(real))
    data = jax.vmap(lambda q, u: d0.replace(qpos=q, qvel=jnp.zeros_like(d0.qvel), ctrl=u))(qpos, ctrl0)
    initial, chunk = _functions(s)
    key = (n, every, impl, str(device), bool(FLOAT64))
    gc = put(gravcomp.astype(real))
    fn, c = _compiled("initial", initial, (base, fields, gc, data), key)
    compile_s += c
    deepest, found = (np.asarray(x) for x in fn(base, fields, gc, data))
    run = BatchRun(gripper, params, protocol, dt, every, st.start_q, st.gains, st.limit, st.obj_radius)
    run.initial(np.arange(n), np.where(found, deepest, 0.0))
    ids = np.arange(n)
    traj = _trajectories(gripper, lay, n) if keep else None
    chunk_fn = None
    steps = 0
    while run.running.any():
        fingers, hand, gravity = run.chunk(ids)
        gravcomp[:, lay.obj_body] = np.where(gravity, 0.0, 1.0)
        control = np.zeros((n, every, m.nu))
        control[:, :, :6] = hand
        control[:, :, lay.finger_act] = fingers
        args = (base, fields, put(gravcomp.astype(real)), data, put(control.astype(real)))
        if chunk_fn is None:
            chunk_fn, c = _compiled("chunk", chunk, args, key)
            compile_s += c
        data, per_step, obs = chunk_fn(*args)
        speed, spin, finite, xpos, xquat = (np.asarray(x) for x in per_step)
        obs = {k: np.asarray(v, dtype=np.float64) if v.dtype != bool else np.asarray(v) for k, v in obs.items()}
        if keep:
            _keep(traj, run, xpos, xquat, obs, dt, every)
        run.motion(ids, speed.astype(np.float64), spin.astype(np.float64), finite)
        run.check(ids, _check(obs, finite[:, -1]))
        steps += every
    outcomes = run.outcomes()
    if keep:
        for o, t in zip(outcomes, traj):
            o.trajectory = {k: (v if k in ("link_names", "link_boxes") else np.asarray(v)) for k, v in t.items()}
    last_timing.clear()
    last_timing.update(compile_s=compile_s, run_s=time.perf_counter() - t_start - compile_s, n=n, steps=steps)
    return outcomes


def _check(obs: dict, finite: np.ndarray) -> Check:
    """The protocol's check from the observations; worlds whose state is not finite (already
    unstable, so the check ignores them) get a harmless pose."""
    bad = ~finite | ~np.all([np.isfinite(v).reshape(len(finite), -1).all(axis=1) for v in obs.values()], axis=0)
    o = {k: v.copy() for k, v in obs.items()}
    for k in ("palm_quat", "obj_quat"):
        o[k][bad] = [1.0, 0.0, 0.0, 0.0]
    for k in ("palm_pos", "obj_pos", "com", "com_vel", "finger_q", "finger_qd"):
        o[k][bad] = 0.0
    return Check(touching=o["touching"], force=o["force"], deepest=np.minimum(o["deepest"], 0.0),
                 any_contact=o["any_contact"], finger_q=o["finger_q"], finger_qd=o["finger_qd"],
                 world_from_palm=_poses(o["palm_pos"], o["palm_quat"]),
                 world_from_object=_poses(o["obj_pos"], o["obj_quat"]), com=o["com"], com_velocity=o["com_vel"])


def _trajectories(gripper: Gripper, lay, n: int) -> list[dict]:
    from .mujoco import shown_links  # the recordings' links, as the mujoco engine shows them

    names, boxes = shown_links(gripper, lay)
    return [{"object": [], "links": [], "phase": [], "time": [], "force": [], "link_names": names,
             "link_boxes": boxes} for _ in range(n)]


def _keep(traj, run: BatchRun, xpos, xquat, obs, dt: float, every: int) -> None:
    """Append a chunk's states to the trajectories of the worlds still running (before the
    chunk's check), as the mujoco engine does: the object's pose and the palm's and pads' poses
    per step, and the fingers' total force at the check."""
    for w in np.flatnonzero(run.running):
        t = traj[w]
        for k in range(every):
            s = run.step + k
            t["object"].append(np.concatenate([xpos[w, k, 0], xquat[w, k, 0]]).astype(np.float64))
            t["links"].append(np.concatenate([xpos[w, k, 1:], xquat[w, k, 1:]], axis=1).astype(np.float64))
            t["phase"].append(run.phase_at(int(w), s))
            t["time"].append((s + 1) * dt)
        t["force"].append(((run.step + every - 1) * dt, float(obs["force"][w])))
