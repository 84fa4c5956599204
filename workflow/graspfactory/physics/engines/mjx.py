"""The MJX engine (MuJoCo XLA, on JAX): the model and batch of the ``mujoco`` engine, stepped by MJX.

The same model (``mujoco.model_spec``, built without MuJoCo sensors: MJX's JAX implementation has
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
process keeps its own setting). Measured on the tests' boxes (``tests/unit/test_mjx.py``, CPU):
the labels are MuJoCo C's in float32 and in float64 alike, and so are the closed widths, within
0.06 mm (Panda) and about 0.5 mm (2F-85) in either precision, float32 and float64 differing from each
other by up to 0.06 mm. What float64 buys is the motion that follows where a part pivots (below):
it diverges from MuJoCo C's sooner in float32 (a dropped box turned 1.9 rad in float32, 0.26 rad
in float64, 1e-4 rad in MuJoCo C; a held one slipped 5.9, 1.5 and 0.16 mm), and on the CPU it
costs no measurable step or compile time. (On a GPU float32 is faster: :data:`FLOAT64` is the
switch for a bench.)

What differs from the ``mujoco`` engine's labels is the collision, not the precision: for a pad
lying flat on a face, MuJoCo C's mesh collision (``multiccd``) gives four contact points per
geom pair, MJX's convex collider one (its separating-axis test takes the face-face tie for an
edge-edge contact), so a part held by two such pads can turn about the closing axis, resisted
only by the other geom pairs in contact: the 2F-85 closed up to 0.5 mm wider than in MuJoCo C
(a turn of 1 degree about the approach axis widens a 5 x 3 cm box by that), and slip and
rotation figures differ by more than the widths do. Borderline grasps can
therefore get other labels. (The solvers agree in kind: Newton, elliptic cones, the same
impedances, the per-world constants from ``mj_setConst``.) Within MJX, an outcome does not depend on the
other worlds of the batch, but it is not the same to the bit at another batch size (XLA's CPU
code for a batch of one rounds differently from a batch of four: 4e-7 m in a closed width);
two runs of one batch are identical.

The initial-collision check reads the contacts of the first step, which are computed before
anything moves (the state the ``mujoco`` engine's ``mj_forward`` sees), so it needs no compile of
its own.

Settings: ``evaluate.mjx.impl`` ("jax", the default, or "warp" where warp-lang is installed,
passed to ``mjx.put_model``; untested, as warp-lang is not installed here, and the contact
reading raises a clear error if warp's data does not hold MJX's JAX contact arrays) and ``evaluate.mjx.device`` (a JAX platform, e.g. "cpu" or "gpu",
optionally "gpu:1"; None: JAX's default device). The model's numerical settings are
``evaluate.mujoco``'s, the same model as the C engine's.

Compiled chunk functions are cached per process (:data:`CACHE_SIZE`), keyed by the model's
pytree structure (its static fields) and array shapes, the batch size and the engine's settings
(about 40 s a compile on two CPU cores for the tests' boxes, minutes for an object of 8 or
more convex parts on a loaded machine; the step itself then takes milliseconds). What is static in
MJX's model, and so in that key, is the geoms' number, types, bodies, contype/conaffinity,
condim and priority (``collision_driver._geom_groups`` makes one collision call per (geom
types, mesh id, condim) group, and ``make_condim`` fixes the contacts' number from it), and
every numpy field of ``mjx.Model``, the meshes' raw arrays (``mesh_vert`` ...) among them; each
hull's collision data (``_impl.mesh_convex``: vertices, faces of up to 20 vertices, face
normals, edges) are arrays whose shapes are the hull's counts. So that objects share compiles,
each object's model is padded to a shape class (:data:`PAD`, :func:`shape_class`): the number of
parts to the next power of two with padding parts that never touch (``mujoco.model_spec``'s
``dummy_parts``: massless, 100 m away), each hull's collision arrays to the class's counts (rows
repeated, which changes no choice the collider makes), and the static fields the step does not
read replaced by placeholders that raise if read (:data:`UNUSED_STATIC`). Two objects of one
class then have one pytree structure and shapes, hence one compile, in this process's cache
and, across processes (the evaluate rule runs one per object), in JAX's persistent compilation
cache, which keys on the lowered program (``evaluate.mjx.compile_cache``, by default
``results/cache/jax`` in the run's directory; or ``JAX_COMPILATION_CACHE_DIR``).
Measured (Panda, 4 worlds, the protocol at 0.4 of its length, two loaded CPU cores): the
kingpin nut (8 parts) and the strut (5 parts and 3 padding parts), class (8, 16, 16, 8, 32),
ran through one compile (76 s; the strut then 0 s, and 12 s of tracing and cache loading in a
fresh process with the persistent cache), the strut's outcomes from the nut's compile
bit-identical to those from its own. Padded against unpadded, the labels were the same (8 of
8 trials) and the figures not to the bit, though the collider's output for a padded hull is
(100 of 100 box-hull poses): XLA compiles the whole step otherwise for other shapes, as for
another batch size. Closed widths agreed within 5e-7 m where the part held, within 70 um and
slips within 21 mm in trials that lost their part (a falling part amplifies the rounding).
Padding costs step time: 14.4 s against 6.5 s unpadded for the strut, 14.5 against 11.6 s for
the nut.
:data:`last_timing` gives the last call's compile and run times and shape class (for benches).
``workers`` is accepted for the engines' common signature and not used: XLA runs its own threads.
"""

from __future__ import annotations

import time

import numpy as np

from ...errors import ConfigError
from ...grippers import Gripper
from ..hand import pad_model
from ..protocol import BatchRun, Check, ObjectModel, Outcome
from . import EngineModelError
from .mujoco import _poses, object_frame, settings, setup

#: MJX's JAX implementation has no SDF collision (put_model: "(mjGEOM_BOX, mjGEOM_SDF) collisions not
#: implemented"), so, as MuJoCo, it simulates every object's convex parts and flags the labels of an
#: object whose parts are out of the surface bound
EXACT_SURFACE = False

#: the last simulate_batch call's times (s): compile_s (compiling, 0 when cached), run_s (the
#: rest: setup, stepping and the protocol), n (worlds), steps (the steps run per world)
last_timing: dict = {}

#: float64 (see the module docstring); module-level so that a bench can compare float32
FLOAT64 = True

#: compiled chunks kept per process, one per shape class (:func:`shape_class`) and batch size
CACHE_SIZE = 8
_COMPILED: dict = {}

#: shape classes (module-level, as :data:`FLOAT64`, so that a bench can compare): "pow2" pads each
#: object's model to the next power of two in its number of convex parts and in each hull's
#: vertex, face, face-vertex and edge counts (:func:`shape_class`), so that the objects of a class
#: share one compile; None: each object's model as it is (its own compile)
PAD = "pow2"

#: MJX's Model fields that are static (in the pytree's structure, so in the compile's key) and
#: differ between objects of one shape class, none of them read by ``mjx.step`` (MJX collides
#: meshes from ``_impl.mesh_convex``, arrays, padded here; these raw mesh fields are for
#: rendering and ray casts; ``geom_rbound_hfield`` is read for height fields only; MJX reads no
#: ``*_sameframe``, MuJoCo C's shortcut for frames that coincide, which differs with a part's
#: orientation and with the padding parts'). The compiled
#: chunk gets them as :class:`_Unused`, which raises if read, so that a trace that reads one
#: fails instead of baking one object's value into the class's compile.
UNUSED_STATIC = ("nmeshvert", "nmeshnormal", "nmeshtexcoord", "nmeshface", "nmeshgraph", "nmeshpoly", "nmeshpolyvert",
                 "nmeshpolymap", "mesh_vertadr", "mesh_vertnum", "mesh_faceadr", "mesh_facenum", "mesh_bvhadr",
                 "mesh_bvhnum", "mesh_octadr", "mesh_octnum", "mesh_normaladr", "mesh_normalnum", "mesh_graphadr",
                 "mesh_vert", "mesh_normal", "mesh_face", "mesh_graph", "mesh_pos", "mesh_quat", "mesh_texcoordadr",
                 "mesh_texcoordnum", "mesh_texcoord", "geom_sameframe", "body_sameframe", "site_sameframe")
UNUSED_STATIC_JAX = ("geom_rbound_hfield",)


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
    from mujoco.batch import MODEL_FIELDS

    batch = st.batch()
    out = {}
    for f in MODEL_FIELDS:
        v = batch.expanded(f)
        if v is not None:
            if f.startswith("opt."):
                raise ValueError(f"engine mjx: the batch made option {f} per world, which this engine cannot batch")
            out[f] = np.array(v)
    return out


def refuse_soft_pads(params: dict, gripper: Gripper) -> None:
    """Soft pads (``evaluate.pad_model`` soft) are not built in MJX (their patch is found on the
    CPU before every step): a config error (which the evaluate stage does not take for the
    object's), raised before any model is compiled."""
    if pad_model(params, gripper) == "soft":
        raise ConfigError("evaluate.pad_model soft is built in the SAPIEN and MuJoCo engines; MJX builds "
                         "pad_model box only (docs/decisions.md)")


def _setup(obj, gripper, poses, widths, params, trials, dummy_parts: int = 0):
    """``mujoco.setup`` without sensors (MJX rejects the contact sensors), with ``dummy_parts``
    padding parts (``mujoco.model_spec``)."""
    refuse_soft_pads(params, gripper)  # before the compile: a config error, not the object's
    return setup(obj, gripper, poses, widths, params, trials, sensors=False, dummy_parts=dummy_parts)


def _pow2(n: int, least: int) -> int:
    return max(int(least), 1 << max(int(n) - 1, 0).bit_length())


def class_parts(nparts: int, pad=None) -> int:
    """The number of convex parts an object of ``nparts`` is padded to (``pad``: :data:`PAD`)."""
    pad = PAD if pad is None else pad
    return _pow2(nparts, 1) if pad == "pow2" else int(nparts)


def shape_class(base, pad=None) -> tuple:
    """The shape class of an MJX model: its number of meshes and, padded (``pad``: :data:`PAD`),
    the hulls' vertex, face, vertices-per-face and edge counts (every hull padded to the same).
    MJX's convex collider (``collision_convex._sat_gaussmap``) picks its separating axis, faces
    and edges with ``argmin``/``argmax``, which take the first of equal values, and takes maxima
    and minima over vertices, so rows repeated after a hull's own change none of its choices; a
    face's vertices are padded by repeating its last, as MJX pads them itself
    (``mesh._merge_coplanar``, ``collision_convex._convex_convex``): degenerate edges, whose
    clipping planes have no normal and clip nothing. The figures are not the same to the bit
    (XLA's CPU code for other shapes rounds otherwise, as for another batch size): see the
    module docstring."""
    pad = PAD if pad is None else pad
    cs = [c for c in base._impl.mesh_convex if c is not None]
    if not cs:
        return (0, 0, 0, 0, 0)
    v = max(c.vert.shape[0] for c in cs)
    f = max(c.face.shape[0] for c in cs)
    fv = max(c.face.shape[1] for c in cs)
    e = max(c.edge.shape[0] for c in cs)
    if pad == "pow2":
        # at least 16 vertices, 16 faces of 8 and 32 edges, so that small hulls share a class
        # (a box has 8 vertices: at 8 or more a box-hull pair keeps its order in the collider)
        v, f, e = _pow2(v, 16), _pow2(f, 16), _pow2(e, 32)
        fv = min(_pow2(fv, 8), max(fv, 20))  # MJX merges at most 20 vertices into a face
    return (len(base._impl.mesh_convex), v, f, fv, e)


def _pad_convex(c, cls, put):
    """A hull's ``ConvexMesh`` padded to the class's counts (see :func:`shape_class`), its arrays
    ``put`` on the device."""
    _, v, f, fv, e = cls

    def grow(x, n, axis=0):
        x = np.asarray(x)
        if x.shape[axis] == n:
            return x
        widths = [(0, 0)] * x.ndim
        widths[axis] = (0, n - x.shape[axis])
        return np.pad(x, widths, mode="edge")

    face = grow(grow(c.face, fv, axis=1), f)
    return c.replace(vert=put(grow(c.vert, v)), face=put(face), face_normal=put(grow(c.face_normal, f)),
                     edge=put(grow(c.edge, e)), edge_face_normal=put(grow(c.edge_face_normal, e)))


class _Unused:
    """Stands for a static model field the step does not read (:data:`UNUSED_STATIC`); reading
    it, other than as the pytree's metadata, raises."""

    def __init__(self, name):
        object.__setattr__(self, "name", name)

    @property
    def array(self):  # the pytree's unflattening takes a numpy field's .array
        return self

    def _fail(self, *a, **k):
        raise RuntimeError(f"engine mjx: the step read the model field {self.name}, which the shape class pads "
                           "away; it cannot share compiles")

    __getitem__ = __len__ = __iter__ = __array__ = __int__ = __index__ = __float__ = __bool__ = _fail
    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = __lt__ = __le__ = __gt__ = __ge__ = _fail

    def __getattr__(self, attr):
        if attr.startswith("__"):
            raise AttributeError(attr)
        raise RuntimeError(f"engine mjx: the step read {attr} of the model field {self.name}, which the shape class "
                           "pads away; it cannot share compiles")

    def __eq__(self, other):  # pytree structures compare their metadata
        return self.name == other.name if isinstance(other, _Unused) else NotImplemented

    def __hash__(self):
        return hash(("_Unused", self.name))

    def __repr__(self):
        return f"_Unused({self.name!r})"


def _classed(base, cls, put):
    """``base`` in its shape class: its hulls padded, the unread static fields replaced
    (:class:`_Unused`), so that the models of one class have one pytree structure and shapes."""
    impl = base._impl
    convex = tuple(None if c is None else _pad_convex(c, cls, put) for c in impl.mesh_convex)
    impl = impl.replace(mesh_convex=convex, **{f: _Unused(f) for f in UNUSED_STATIC_JAX})
    return base.replace(_impl=impl, **{f: _Unused(f) for f in UNUSED_STATIC})


def _put_model(m, impl: str, device):
    from mujoco import mjx

    try:
        return mjx.put_model(m, device=device, impl=impl)
    except NotImplementedError as e:
        raise EngineModelError(f"engine mjx: MJX ({impl}) cannot step this model: {e}") from e


class _Static:
    """Model indices the compiled functions use (numpy, so they are constants in the trace)."""

    def __init__(self, m, lay):
        import mujoco

        self.obj = lay.obj_body
        self.palm = lay.palm_body
        self.pads = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, p) for p in lay.pads]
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
        # bodies whose poses come back every step (trajectories): the object and the bodies a
        # recording shows (palm, pads, the links that turn with the drivers)
        self.shown = np.array([self.obj] + [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in lay.shown])

    def key(self) -> tuple:
        return (self.obj, self.palm, tuple(self.pads), self.shown.tobytes(), self.geom_body.tobytes(), self.hand_body.tobytes(),
                self.qadr.tobytes(), self.dadr.tobytes())


def _active(d, s: _Static):
    """Per contact: whether it is an active (``dist < 0``) hand-object contact, its dist and its
    two geoms' bodies."""
    import jax.numpy as jnp

    c = getattr(d._impl, "contact", None)
    if c is None:
        raise ValueError(f"engine mjx: this engine reads contacts from MJX's JAX data; the {d.impl} "
                         "implementation's data lays them out otherwise, which it does not read (use impl 'jax')")
    body = jnp.asarray(s.geom_body)[c.geom]  # (ncon, 2)
    hand = jnp.asarray(s.hand_body)[body]
    is_obj = body == s.obj
    active = (c.dist < 0) & ((hand[:, 0] & is_obj[:, 1]) | (hand[:, 1] & is_obj[:, 0]))
    return active, c.dist, body


def _contacts(m, d, s: _Static):
    """:func:`_active`, and each contact's world-frame force on the object."""
    import jax.numpy as jnp
    from mujoco.mjx._src import support

    active, dist, body = _active(d, s)
    c = d._impl.contact
    force = jnp.zeros((dist.shape[0], 3), dtype=dist.dtype)
    for dim in sorted(set(np.asarray(c.dim).tolist())):
        f, idx = support.contact_force_dim(m, d, int(dim))
        if len(idx):
            # contact frame -> world; the normal points from geom 1 to geom 2, and the force in
            # the frame is the one geom 2 receives
            world = jnp.einsum("ki,kij->kj", f[:, :3], c.frame[idx].reshape(-1, 3, 3))
            force = force.at[idx].set(world)
    return active, dist, body, jnp.where((body[:, 1] == s.obj)[:, None], force, -force)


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
        "obj_pos": d.xpos[s.obj], "obj_quat": d.xquat[s.obj],  # the body's (at its centre of mass): _check moves them
        "com": d.xipos[s.obj],
        "com_vel": d.cvel[s.obj, 3:],  # the object is its own root: cvel is at its centre of mass
    }


def _motion(d, s: _Static):
    """Per step: the object's speed and spin, whether the state is finite, the shown bodies'
    poses, and the deepest hand-object contact (the first step's is the initial check's)."""
    import jax.numpy as jnp

    v = d.cvel[s.obj]
    finite = jnp.all(jnp.isfinite(d.qpos)) & jnp.all(jnp.isfinite(d.qvel)) & jnp.all(jnp.isfinite(v))
    active, dist, _ = _active(d, s)
    return (jnp.linalg.norm(v[3:]), jnp.linalg.norm(v[:3]), finite, d.xpos[s.shown], d.xquat[s.shown],
            jnp.min(jnp.where(active, dist, 0.0)))


def _functions(s: _Static):
    """The batched chunk (not yet jitted)."""
    import jax
    from mujoco import mjx

    def world_model(base, fields, gravcomp):
        return base.replace(**fields, body_gravcomp=gravcomp)

    def chunk(base, fields, gravcomp, d, ctrl):
        def one(fields, gravcomp, d, ctrl):
            m = world_model(base, fields, gravcomp)

            def body(carry, u):
                d = carry[0]
                q, qd = d.qpos, d.qvel  # the state this step starts from
                d = mjx.step(m, d.replace(ctrl=u))
                return (d, q, qd), _motion(d, s)

            (d, q, qd), per_step = jax.lax.scan(body, (d, d.qpos, d.qvel), ctrl)
            return d, per_step, _observe(m, d, q, qd, s)

        return jax.vmap(one)(fields, gravcomp, d, ctrl)

    return chunk


def _compiled(fn, args, key_extra) -> tuple[object, float]:
    """``fn`` jitted and compiled for ``args``, from the cache where it is there: (compiled,
    seconds spent compiling). The key is the arguments' structure (the model's static fields
    included) and shapes, and ``key_extra``."""
    import jax

    leaves, tree = jax.tree_util.tree_flatten(args)
    key = (tree, tuple((np.shape(x), str(x.dtype)) for x in leaves), key_extra)
    if key in _COMPILED:
        _COMPILED[key] = _COMPILED.pop(key)  # most recently used last
        return _COMPILED[key], 0.0
    t0 = time.perf_counter()
    try:
        compiled = jax.jit(fn).lower(*args).compile()
    except NotImplementedError as e:  # MJX traces what it cannot step only here
        raise ValueError(f"engine mjx: MJX cannot step this model: {e}") from e
    _COMPILED[key] = compiled
    while len(_COMPILED) > CACHE_SIZE:
        _COMPILED.pop(next(iter(_COMPILED)))
    return compiled, time.perf_counter() - t0


def _persistent_cache(path) -> None:
    """JAX's persistent compilation cache in ``path`` (``evaluate.mjx.compile_cache``), where none
    is set yet (``JAX_COMPILATION_CACHE_DIR`` or an earlier call): a job then loads the chunk that
    another job of the run compiled for the same shape class (a loaded chunk is the same program:
    its outcomes are bit-identical). Every compile is kept, however quick."""
    import jax

    if not path or jax.config.jax_compilation_cache_dir:
        return
    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)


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
    _persistent_cache(ms.get("compile_cache"))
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
    pad = PAD if impl == "jax" else None  # warp's model holds no mesh_convex
    st = _setup(obj, gripper, poses, widths, params, trials, class_parts(len(obj.hulls), pad) - len(obj.hulls))
    m, lay = st.model, st.layout
    s = _Static(m, lay)
    base = _put_model(m, impl, device)
    cls = shape_class(base, pad) if impl == "jax" else None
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
    if pad:
        base = _classed(base, cls, put)
    ctrl0 = np.zeros((n, m.nu))
    ctrl0[:, lay.finger_act] = st.start_q
    qpos, ctrl0 = put(st.qpos.astype(real)), put(ctrl0.astype(real))
    data = jax.vmap(lambda q, u: d0.replace(qpos=q, qvel=jnp.zeros_like(d0.qvel), ctrl=u))(qpos, ctrl0)
    chunk = _functions(s)
    key = (every, impl, str(device), bool(FLOAT64), s.key())
    run = BatchRun(gripper, params, protocol, dt, every, st.start_q, st.gains, st.limit, st.obj_radius)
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
            chunk_fn, c = _compiled(chunk, args, key)
            compile_s += c
        data, per_step, obs = chunk_fn(*args)
        speed, spin, finite, xpos, xquat, deepest = (np.array(x) for x in per_step)
        if steps == 0:  # the first step's contacts are the start's, which no step has moved yet
            run.initial(ids, deepest[:, 0].astype(np.float64))
        obs = {k: np.asarray(v, dtype=np.float64) if v.dtype != bool else np.asarray(v) for k, v in obs.items()}
        finite[:, -1] &= np.all([np.isfinite(v).reshape(n, -1).all(axis=1) for v in obs.values()], axis=0)
        if keep:
            _keep(traj, run, xpos, xquat, obs, dt, every, lay.body_from_object)
        run.motion(ids, speed.astype(np.float64), spin.astype(np.float64), finite)
        run.check(ids, _check(obs, finite[:, -1], lay.body_from_object))
        steps += every
    outcomes = run.outcomes()
    if keep:
        for o, t in zip(outcomes, traj):
            o.trajectory = {k: (v if k in ("link_names", "link_boxes") else np.asarray(v)) for k, v in t.items()}
    last_timing.clear()
    last_timing.update(compile_s=compile_s, run_s=time.perf_counter() - t_start - compile_s, n=n, steps=steps,
                       shape_class=cls, parts=len(obj.hulls))
    return outcomes


def _check(obs: dict, finite: np.ndarray, body_from_object: np.ndarray) -> Check:
    """The protocol's check from the observations (the object's pose: its mesh frame's, from its
    body's and ``body_from_object``); worlds whose state is not finite (already unstable, so the
    check ignores them) get a harmless pose."""
    bad = ~finite
    o = {k: v.copy() for k, v in obs.items()}
    for k in ("palm_quat", "obj_quat"):
        o[k][bad] = [1.0, 0.0, 0.0, 0.0]
    for k in ("palm_pos", "obj_pos", "com", "com_vel", "finger_q", "finger_qd"):
        o[k][bad] = 0.0
    return Check(touching=o["touching"], force=o["force"], deepest=np.minimum(o["deepest"], 0.0),
                 any_contact=o["any_contact"], finger_q=o["finger_q"], finger_qd=o["finger_qd"],
                 world_from_palm=_poses(o["palm_pos"], o["palm_quat"]),
                 world_from_object=_poses(o["obj_pos"], o["obj_quat"]) @ body_from_object, com=o["com"],
                 com_velocity=o["com_vel"])


def _trajectories(gripper: Gripper, lay, n: int) -> list[dict]:
    from .mujoco import shown_links  # the recordings' links, as the mujoco engine shows them

    names, boxes = shown_links(gripper, lay)
    return [{"object": [], "links": [], "phase": [], "time": [], "force": [], "link_names": names,
             "link_boxes": boxes} for _ in range(n)]


def _keep(traj, run: BatchRun, xpos, xquat, obs, dt: float, every: int, body_from_object: np.ndarray) -> None:
    """Append a chunk's states to the trajectories of the worlds still running (before the
    chunk's check), as the mujoco engine does: the object's pose (its mesh frame's) and the palm's
    and pads' poses per step, and the fingers' total force at the check."""
    for w in np.flatnonzero(run.running):
        t = traj[w]
        pos, quat = object_frame(xpos[w, :, 0], xquat[w, :, 0], body_from_object)
        for k in range(every):
            s = run.step + k
            t["object"].append(np.concatenate([pos[k], quat[k]]))
            t["links"].append(np.concatenate([xpos[w, k, 1:], xquat[w, k, 1:]], axis=1).astype(np.float64))
            t["phase"].append(run.phase_at(int(w), s))
            t["time"].append((s + 1) * dt)
        t["force"].append(((run.step + every - 1) * dt, float(obs["force"][w])))
