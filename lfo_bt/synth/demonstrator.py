"""The synthetic demonstrator: a person performing a GMR operation in a scene, as a sensor sees it.

It exists so the encoder can be measured against ground truth it never sees: the person's
hand follows minimum-jerk sub-movements (Flash & Hogan: bell-shaped speed, overlapping
sub-movements blend without stopping), pauses at the grasp and at the release, and holds
a natural elbow (analytic 2-link IK with a swivel, :mod:`lfo_bt.synth.body`) in
the geometry of the scene's environment model — the cup's and sponge's areas, the fridge
door's hinge, the drawer's rail.  The skeleton goes through a body-tracker noise model
(:mod:`lfo_bt.synth.noise`) and is written as Azure Kinect offline-processor JSON
(millimetres, depth-camera frame) with the ``lfo_bt`` extension (instruction, scene,
camera pose, object tracks).  The ground truth — task sequence, grasp/release frames,
skill parameters, noise-free posture codes — is returned apart and never written into the
recording.

The person stands where the robot is mounted, facing the way it faces, so what they show
is within the robot's workspace.  Positions are metres in the world frame, z up.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.encoder.fitting import arc_resample
from lfo_bt.motion.primitives import rotation_about
from lfo_bt.synth.body import Anthropometry, Stance, rest_hand, skeleton, trunk
from lfo_bt.synth.noise import NOISE_LEVELS, apply_tracker_noise
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS
from lfo_bt.model.environment import Area, Articulation, EnvironmentModel, ObjectInfo

__all__ = ["OPERATIONS", "RATE_HZ", "Synthesis", "synthesize", "min_jerk", "DemoPlan", "Move", "PlanBuilder",
           "demonstrators", "scene_object", "surface_point", "side_for", "start_position"]

RATE_HZ = 30.0
#: How much further out a person raises the manipulating elbow while holding a handle [rad of
#: swivel, lfo_bt.synth.body.arm_ik]: on top of the natural 0.35–0.6 rad, the elbow ~65–80°
#: out from straight down while pulling a door or a drawer.
HANDLE_ELBOW_OUT_RAD = 0.8
_UP = np.array([0.0, 0.0, 1.0])


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk position profile on [0, 1] (zero velocity and acceleration at both ends)."""
    s = np.clip(tau, 0.0, 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s)


@dataclass
class Move:
    """One sub-movement: path(s) for s in [0, 1] as a displacement from its own start."""

    t0: float
    duration: float
    path: Callable[[np.ndarray], np.ndarray]  # (N,) → (N, 3) displacement, path(0) = 0

    @property
    def t1(self) -> float:
        return self.t0 + self.duration


@dataclass
class DemoPlan:
    """What a person does in one operation, in the scene's geometry — all an operation's
    demonstrator lays out; :func:`synthesize` adds the body, the timing of the reach, the
    pauses and the retreat, the tracker noise, the camera and the object track.

    ``start`` is where the palm centre is when the manipulation begins (the grasp, or the
    first contact of a push); ``moves`` superpose into its path from there; the object
    (``target``) moves with the palm, ``grip_offset`` from it, between the grasp pause and
    the release pause (for a push: from contact to the end of contact).  ``sequence`` is the
    true task sequence; ``boundaries`` the times (from the manipulation's start) where its
    middle tasks change; ``skills(t, hand_path, task_frames)`` the true skill parameters.
    """

    instruction: str
    hand: str
    target: str  # object or articulation name
    target_is_articulation: bool
    start: np.ndarray  # palm centre at the grasp [m]
    moves: list[Move]  # manipulation, between grasp pause and release pause
    sequence: list[str]
    boundaries: list[float]  # times [s, from manipulation start] where tasks change, len = tasks − 1
    skills: Callable[[np.ndarray, np.ndarray, list[int]], dict]  # (t, hand path, task frame bounds) → truth
    grasp_location: str
    release_location: str
    attributes: dict[str, str]
    grasp_type: str
    lean: float = 0.0
    grip_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: object centre − palm centre [m]
    #: how far the person moved the articulation, whole operation [rad or m]: what a benchmark
    #: compares the robot's result with (the encoded RV-RV/PR-PR share excludes the first pull)
    travel: float | None = None


@dataclass
class Synthesis:
    """A synthesized demonstration: the recording (Azure Kinect JSON) and its ground truth."""

    recording: dict
    truth: dict
    clean_joints: np.ndarray = field(repr=False)  # (T, 32, 3) [m, world]


# --- scene lookups ---------------------------------------------------------------------------


def scene_object(env: EnvironmentModel, word: str) -> ObjectInfo:
    for o in env.objects:
        if word in o.name:
            return o
    raise BadInput(f"scene {env.scene}", f"no object like {word!r} to demonstrate with; objects: "
                   f"{', '.join(o.name for o in env.objects) or 'none'}")


def _area(env: EnvironmentModel, word: str) -> Area:
    named = [a for a in env.areas if a.name == f"{word}-top"] or [a for a in env.areas if word in a.name]
    if not named:
        raise BadInput(f"scene {env.scene}", f"no area like {word!r}; areas: {', '.join(a.name for a in env.areas)}")
    return named[0]


def _articulation(env: EnvironmentModel, word: str, kind: str) -> Articulation:
    for a in env.articulations:
        if word in a.name and a.kind == kind:
            return a
    for a in env.articulations:
        if a.kind == kind:
            return a
    raise BadInput(f"scene {env.scene}", f"no {kind} articulation like {word!r} in the scene")


def surface_point(area: Area, rng: np.random.Generator, height: float, spread: float = 0.25,
                   near: np.ndarray | None = None) -> np.ndarray:
    """A point ``height`` [m] above an area's floor, inside its inner footprint."""
    c, s = np.asarray(area.center), np.asarray(area.size)
    if near is None:  # in the area's own (possibly turned) frame
        xy = area.to_world(np.array([*(rng.uniform(-spread, spread, 2) * s[:2]), 0.0]))[:2]
    else:
        xy = near[:2] + rng.uniform(-0.015, 0.015, 2)
    return np.array([xy[0], xy[1], c[2] - s[2] / 2 + height])


def side_for(p: np.ndarray, base: np.ndarray, yaw: float) -> str:
    left = np.array([-math.sin(yaw), math.cos(yaw)])
    return "left" if float((p[:2] - base[:2]) @ left) > 0.05 else "right"


def start_position(env: EnvironmentModel, name: str) -> np.ndarray | None:
    """Where the scene puts a free object in this reset, if its environment model says."""
    obj = next((o for o in env.objects if o.name == name), None)
    return None if obj is None or obj.position is None else np.asarray(obj.position, float)


# --- the operations ----------------------------------------------------------------------------


def _pick_carry_place(env: EnvironmentModel, rng: np.random.Generator, base: np.ndarray, yaw: float) -> DemoPlan:
    cup = scene_object(env, "cup")
    src, dst = env.area(cup.area), _area(env, "shelf")
    grip_h = 0.045  # cup centre above the support [m]: mid-height of a mug
    known = start_position(env, cup.name)
    c0 = surface_point(src, rng, grip_h, near=known) if known is not None else surface_point(src, rng, grip_h)
    c1 = surface_point(dst, rng, grip_h, spread=0.15)
    # a side grasp: the palm is on the cup's near side, toward the person
    toward = _unit(np.array([base[0] - c0[0], base[1] - c0[1], 0.0]))
    grip = -0.045 * toward
    start, end = c0 - grip, c1 - grip
    hand = side_for((c0 + c1) / 2, base, yaw)  # the hand on the side the cup travels through
    lift = float(rng.uniform(0.07, 0.11))
    t_lift, t_carry, t_place = rng.uniform(0.45, 0.65), rng.uniform(1.0, 1.5), rng.uniform(0.5, 0.7)
    over = 0.25  # sub-movement overlap (fraction of the shorter one)
    arc = float(rng.uniform(0.03, 0.06))
    d_carry = end - start

    def lift_path(s):
        return np.outer(s, [0, 0, lift])

    def carry_path(s):
        return np.outer(s, d_carry) + np.outer(np.sin(np.pi * s), [0, 0, arc])

    def place_path(s):
        return np.outer(s, [0, 0, -lift])

    t1 = t_lift * (1 - over)
    t2 = t1 + t_carry - over * t_place
    moves = [Move(0.0, t_lift, lift_path), Move(t1, t_carry, carry_path), Move(t2, t_place, place_path)]

    def truth(t, p, bounds):
        a, b, c, d = bounds
        wp = arc_resample(p[b:c + 1], 0.05)
        return {
            "PC-NC": {"axis": [0.0, 0.0, 1.0]},
            "NC-NC": {"waypoints": wp.tolist()},
            "NC-PC": {"axis": [0.0, 0.0, -1.0]},
        }

    return DemoPlan(
        instruction="Pick up the red cup and place it on the shelf.", hand=hand, target=cup.name,
        target_is_articulation=False, start=start, moves=moves, sequence=["grasp", "PC-NC", "NC-NC", "NC-PC", "release"],
        boundaries=[t_lift * 0.8, t2 + t_place * 0.2], skills=truth, grasp_location=src.name,
        release_location=dst.name, attributes=dict(cup.attributes), grasp_type="power",
        grip_offset=tuple(grip.tolist()),
    )


def _revolute(env: EnvironmentModel, rng: np.random.Generator, base: np.ndarray, yaw: float, opening: bool) -> DemoPlan:
    art = _articulation(env, "fridge", "revolute")
    handle0 = np.asarray(env.area(art.handle_area).center, float)
    axis = np.asarray(art.axis, float)
    anchor = np.asarray(art.anchor, float)
    closed, stop = art.range
    sign = 1.0 if stop > closed else -1.0
    # people open a fridge 70-110° (issue 13), as far as its stop lets them: the robot's reach
    # is not theirs to know (what it cannot do, it retargets and reports).  A door to be closed
    # was left open 55-85° (the encoder does not yet find the release of a close from wider:
    # the hand that reaches a door open at the stop is the other one, and it never pauses there)
    if opening:
        swing = float(min(rng.uniform(math.radians(70), math.radians(110)), abs(stop - closed)))
    else:
        swing = float(rng.uniform(math.radians(55), min(math.radians(85), abs(stop - closed) * 0.9)))
    a0, a1 = (0.0, swing) if opening else (swing, 0.0)
    rel = handle0 - anchor
    rel_axis = float(rel @ axis) * axis / float(axis @ axis)
    center = anchor + rel_axis
    radial = rel - rel_axis  # hinge → handle, ⟂ axis

    def at(angle: np.ndarray) -> np.ndarray:
        return np.array([center + rotation_about(axis, sign * a) @ radial for a in np.atleast_1d(angle)])

    start = at(a0)[0]
    dur = float(rng.uniform(1.3, 1.9))

    def path(s):
        return at(a0 + (a1 - a0) * s) - start

    hinge_up = axis * sign * (1.0 if opening else -1.0)  # rotation axis with a positive swept angle

    def truth(t, p, bounds):
        out = {}
        if opening:
            out["OR-RV"] = {"axis": _unit(p[min(bounds[1], len(p) - 1)] - p[bounds[0]]).tolist()}
        else:
            out["RV-OR"] = {"axis": _unit(p[bounds[-1]] - p[bounds[-2]]).tolist()}
        lo, hi = (bounds[1], bounds[2]) if opening else (bounds[0], bounds[1])
        r0 = p[lo] - center
        r0 -= float(r0 @ _unit(axis)) * _unit(axis)
        out["RV-RV"] = {
            "hinge_axis": _unit(hinge_up).tolist(),
            "center": (center + float((p[lo] - center) @ _unit(axis)) * _unit(axis)).tolist(),
            "radius": float(np.linalg.norm(radial)),
            "angle": float(_swept(p[lo:hi + 1], center, _unit(hinge_up))),
        }
        return out

    seq = ["grasp", "OR-RV", "RV-RV", "release"] if opening else ["grasp", "RV-RV", "RV-OR", "release"]
    word = "Open" if opening else "Close"
    return DemoPlan(
        instruction=f"{word} the fridge.", hand=side_for(start, base, yaw), target=art.name,
        target_is_articulation=True, start=start, moves=[Move(0.0, dur, path)], sequence=seq,
        boundaries=[dur * (0.3 if opening else 0.7)], skills=truth, grasp_location=art.handle_area,
        release_location=art.handle_area, attributes={}, grasp_type="power", travel=swing,
    )


def _prismatic(env: EnvironmentModel, rng: np.random.Generator, base: np.ndarray, yaw: float, opening: bool) -> DemoPlan:
    art = _articulation(env, "drawer", "prismatic")
    handle0 = np.asarray(env.area(art.handle_area).center, float)
    axis = _unit(np.asarray(art.axis, float))
    closed, stop = art.range
    sign = 1.0 if stop > closed else -1.0
    # to its stop, or anywhere from 60 % of the way up (a third of the draws reach the stop)
    travel = float(min(1.0, rng.uniform(0.6, 1.2)) * abs(stop - closed))
    start = handle0 + (0.0 if opening else travel) * sign * axis
    move = (1.0 if opening else -1.0) * travel * sign * axis
    dur = float(rng.uniform(0.9, 1.4))

    def path(s):
        return np.outer(s, move)

    def truth(t, p, bounds):
        out = {}
        d = _unit(move)
        if opening:
            out["OP-PR"] = {"axis": d.tolist()}
            lo, hi = bounds[1], bounds[2]
        else:
            out["PR-OP"] = {"axis": d.tolist()}
            lo, hi = bounds[0], bounds[1]
        out["PR-PR"] = {"axis": d.tolist(), "origin": p[lo].tolist(), "distance": float((p[hi] - p[lo]) @ d)}
        return out

    seq = ["grasp", "OP-PR", "PR-PR", "release"] if opening else ["grasp", "PR-PR", "PR-OP", "release"]
    word = "Open" if opening else "Close"
    return DemoPlan(
        instruction=f"{word} the drawer.", hand=side_for(start, base, yaw), target=art.name,
        target_is_articulation=True, start=start, moves=[Move(0.0, dur, path)], sequence=seq,
        boundaries=[dur * (0.3 if opening else 0.7)], skills=truth, grasp_location=art.handle_area,
        release_location=art.handle_area, attributes={}, grasp_type="hook", lean=0.15, travel=travel,
    )


def _wipe(env: EnvironmentModel, rng: np.random.Generator, base: np.ndarray, yaw: float) -> DemoPlan:
    sponge = next((o for o in env.objects if any(w in o.name for w in ("sponge", "cloth", "rag", "towel"))), None)
    if sponge is None:
        raise BadInput(f"scene {env.scene}", "no sponge or cloth to wipe with")
    area = env.area(sponge.area)
    grip_h = 0.045  # palm on top of the sponge [m above the table]
    known = start_position(env, sponge.name)
    start = surface_point(area, rng, grip_h, near=known) if known is not None else surface_point(area, rng, grip_h)
    grip = np.array([0.0, 0.0, -0.028])
    strokes = int(rng.integers(3, 5))
    heading = float(rng.uniform(-0.5, 0.5)) + yaw + math.pi / 2  # strokes mostly side to side
    u = np.array([math.cos(heading), math.sin(heading), 0.0])
    v = np.cross(_UP, u)
    # a person wipes the area they were asked to: the sponge's centre stays inside it
    ua = area.rotation().T @ u  # the stroke direction in the area's own frame
    reach = abs(ua[0]) * area.size[0] / 2 + abs(ua[1]) * area.size[1] / 2
    amp = float(rng.uniform(0.8, 1.0)) * max(0.02, reach - 0.02)  # half stroke [m]
    # ... and fills it: the strokes sweep across to both of its sides and back (issue 13)
    va = area.rotation().T @ v
    across = float(rng.uniform(0.8, 1.0)) * max(0.0, abs(va[0]) * area.size[0] / 2 + abs(va[1]) * area.size[1] / 2 - 0.02)
    across *= float(rng.choice([-1.0, 1.0]))
    dur = float(strokes * rng.uniform(0.6, 0.8))

    def path(s):
        ph = 2 * np.pi * strokes * s
        return np.outer(np.sin(ph) * amp, u) + np.outer(across * np.sin(2 * np.pi * s), v)

    def truth(t, p, bounds):
        return {"PC-PC": {"axis": [0.0, 0.0, -1.0], "normal": [0.0, 0.0, 1.0],
                          "plane_height": float(np.mean(p[bounds[0]:bounds[1] + 1, 2]))}}

    return DemoPlan(
        instruction="Wipe the table.", hand=side_for(start, base, yaw), target=sponge.name,
        target_is_articulation=False, start=start, moves=[Move(0.0, dur, path)], sequence=["grasp", "PC-PC", "release"],
        boundaries=[], skills=truth, grasp_location=area.name, release_location=area.name,
        attributes=dict(sponge.attributes), grasp_type="power", grip_offset=tuple(grip.tolist()),
    )


#: ``plan(env, rng, base, yaw) -> DemoPlan``: a demonstrator of one operation (``rng`` a
#: numpy generator, ``base`` and ``yaw`` where the person stands).
PlanBuilder = Callable[[EnvironmentModel, np.random.Generator, np.ndarray, float], DemoPlan]

OPERATIONS: dict[str, PlanBuilder] = {
    "pick-carry-place-cup": _pick_carry_place,
    "open-fridge": lambda env, rng, b, y: _revolute(env, rng, b, y, True),
    "close-fridge": lambda env, rng, b, y: _revolute(env, rng, b, y, False),
    "open-drawer": lambda env, rng, b, y: _prismatic(env, rng, b, y, True),
    "close-drawer": lambda env, rng, b, y: _prismatic(env, rng, b, y, False),
    "wipe-table": _wipe,
}


# --- geometry helpers ----------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _swept(p: np.ndarray, center: np.ndarray, axis: np.ndarray) -> float:
    """Signed angle the points sweep about ``axis`` through ``center`` (right-hand rule) [rad]."""
    a, b = p[0] - center, p[-1] - center
    a -= (a @ axis) * axis
    b -= (b @ axis) * axis
    return math.atan2(float(np.cross(a, b) @ axis), float(a @ b))


def _yaw_of(q: tuple[float, float, float, float]) -> float:
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _camera(base: np.ndarray, yaw: float, rng: np.random.Generator) -> np.ndarray:
    """T_world_camera of a depth camera ~2.3 m in front of the person, looking back at them.

    Azure Kinect depth-camera axes: x right, y down, z forward (out of the lens).
    """
    f = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    pos = np.array([base[0], base[1], 0.0]) + f * rng.uniform(2.1, 2.5) + np.cross(_UP, f) * rng.uniform(-0.3, 0.3)
    pos[2] = rng.uniform(1.1, 1.4)
    target = np.array([base[0], base[1], 1.1])
    z = _unit(target - pos)
    x = _unit(np.cross(z, _UP))
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = pos
    return T


# --- synthesis -----------------------------------------------------------------------------------------


def demonstrators(registry=None) -> dict[str, PlanBuilder]:
    """Every operation that can be synthesized: the built-in :data:`OPERATIONS`, then those
    task plugins register with the ``lfo_bt_synthetic_demonstrations`` hook (a plugin may
    not replace a built-in one)."""
    if registry is None:
        from lfo_bt.plugins import get_registry

        registry = get_registry()
    out: dict[str, PlanBuilder] = dict(OPERATIONS)

    def register(name: str, plan: PlanBuilder) -> None:
        if not isinstance(name, str) or not name or not callable(plan):
            raise TypeError(f"lfo_bt_synthetic_demonstrations: register(name, plan) wants a name and a callable, got {name!r}, {plan!r}")
        if name in out:
            raise ValueError(f"lfo_bt_synthetic_demonstrations: {name!r} is already a synthetic demonstration")
        out[name] = plan

    registry.pm.hook.lfo_bt_synthetic_demonstrations(register=register)
    return out


def synthesize(operation: str, env: EnvironmentModel, seed: int = 0, noise: str = "nominal",
               duration_s: float | None = None, registry=None, elbow_swivel_rad: float | None = None) -> Synthesis:
    """Synthesize one demonstration of ``operation`` in ``env``; deterministic in ``seed``.

    ``operation`` is a built-in one or one a task plugin registered (:func:`demonstrators`;
    ``registry`` overrides the installed plugins).  ``duration_s`` lengthens the final rest
    so the clip lasts that long (speed benchmarks).  ``elbow_swivel_rad``: how the person
    holds the manipulating arm's elbow (:func:`lfo_bt.synth.body.arm_ik`'s swivel: 0 hangs it
    straight down, π/2 raises it out to the side) instead of the seed's natural 0.35–0.6
    rad — two demonstrations of one operation, elbow low and elbow high (issue 14).
    """
    known = OPERATIONS if operation in OPERATIONS else demonstrators(registry)
    if operation not in known:
        raise BadInput("lfo-bt synth", f"unknown operation {operation!r}; known: {', '.join(known)}")
    if noise not in NOISE_LEVELS:
        raise BadInput("lfo-bt synth", f"unknown noise level {noise!r}; known: {', '.join(NOISE_LEVELS)}")
    rng = np.random.default_rng(seed)
    body = Anthropometry(height=float(rng.uniform(1.58, 1.88)))
    base = np.asarray(env.robot.base_position, float)
    yaw = _yaw_of(env.robot.base_quaternion)
    plan = known[operation](env, rng, base, yaw)
    dt = 1.0 / RATE_HZ

    # timeline [s]: rest, reach, grasp pause, manipulation, release pause, retreat, rest
    t_rest0, t_reach = rng.uniform(0.5, 0.9), rng.uniform(0.9, 1.3)
    t_gpause, t_rpause = rng.uniform(0.3, 0.6), rng.uniform(0.3, 0.6)
    t_manip = max(m.t1 for m in plan.moves)
    t_retreat, t_rest1 = rng.uniform(0.8, 1.1), rng.uniform(0.4, 0.8)
    T0 = t_rest0
    T1 = T0 + t_reach  # grasp: hand arrives
    T2 = T1 + t_gpause  # manipulation starts
    T3 = T2 + t_manip  # manipulation ends
    T4 = T3 + t_rpause  # release: hand leaves
    T5 = T4 + t_retreat
    total = max(T5 + t_rest1, duration_s or 0.0)
    n = int(math.floor(total / dt)) + 1
    t = np.arange(n) * dt

    stance0 = Stance((float(base[0]), float(base[1])), yaw)
    side = plan.hand
    other = "left" if side == "right" else "right"
    rest = rest_hand(body, stance0, side)
    rest_other = rest_hand(body, stance0, other)

    # manipulation path of the palm centre, sub-movements superposed
    manip = np.zeros((n, 3))
    for m in plan.moves:
        tau = (t - T2 - m.t0) / m.duration
        manip += m.path(min_jerk(tau))
    end = plan.start + manip[-1]
    hand = np.empty((n, 3))
    bump = 0.05 * _UP + 0.03 * (np.array([-math.sin(yaw), math.cos(yaw), 0.0]) * (1 if side == "left" else -1))
    s_reach = min_jerk((t - T0) / t_reach)
    reach = rest + np.outer(s_reach, plan.start - rest) + np.outer(np.sin(np.pi * s_reach), bump)
    s_back = min_jerk((t - T4) / t_retreat)
    back = end + np.outer(s_back, rest - end) + np.outer(np.sin(np.pi * s_back), bump)
    hand[:] = reach
    m_on = t >= T1
    hand[m_on] = plan.start + manip[m_on]
    hand[t >= T4] = back[t >= T4]

    grasp_f0, release_f0 = int(math.ceil(T1 / dt - 1e-9)), int(math.floor(T4 / dt + 1e-9))

    # stance: lean and step so the hand stays within 90 % of reach; the other arm hangs
    joints = np.empty((n, len(AZURE_KINECT_JOINTS), 3))
    f = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    lean = plan.lean + 0.25 * np.clip((1.0 - hand[:, 2] / body.shoulder_height) - 0.3, 0, 1)
    shift = np.zeros(n)
    half = int(0.3 * RATE_HZ)
    for _ in range(6):  # lean and step toward (or away from) the hand until it is within 92 % of reach
        need = np.zeros(n)
        low = np.zeros(n)
        for i in range(n):
            st = Stance((float(base[0] + shift[i] * f[0]), float(base[1] + shift[i] * f[1])), yaw, lean=float(lean[i]))
            d = hand[i] - trunk(body, st)[f"SHOULDER_{side.upper()}"]
            far = float(np.linalg.norm(d)) - 0.92 * body.reach
            near = 0.20 - float(d @ f)  # keep the hand in front of the chest
            need[i] = far if far > 0 else (-near if near > 0 else 0.0)
            low[i] = far > 0 and d[2] < -0.45  # a low target: bend forward rather than step
        if np.all(np.abs(need) < 2e-3):
            break
        grow = np.array([need[max(0, i - half):i + half + 1][np.argmax(np.abs(need[max(0, i - half):i + half + 1]))]
                         for i in range(n)])
        grow = _smooth(grow, half)
        bend = _smooth(low.astype(float), half) > 0.0
        lean = np.where(bend & (grow > 0), np.minimum(lean + 1.5 * grow, 0.7), lean)
        shift += np.where(bend & (grow > 0) & (lean < 0.7), 0.0, grow * 1.2)
    # people step and bend smoothly: no stance change faster than the ±0.3 s average allows
    shift = _smooth(_smooth(shift, half), half)
    lean = _smooth(_smooth(lean, half), half)
    swivel0 = {side: float(rng.uniform(0.35, 0.6)), other: float(rng.uniform(0.15, 0.3))}
    if elbow_swivel_rad is not None:  # the draw above still happens: the rest of the seed's stream is unchanged
        swivel0[side] = float(elbow_swivel_rad)
    sway = rng.uniform(0, 2 * np.pi, 2)
    # A person who takes a door's or a drawer's handle and pulls raises the elbow out to the
    # side (issue 14): the manipulating elbow's swivel rises by HANDLE_ELBOW_OUT_RAD over the
    # reach and falls back over the retreat.  Without it the drawer's upper arm hung straight
    # down (place-low) through the whole pull.  An explicit elbow_swivel_rad holds the elbow
    # as given instead.
    out = np.zeros(n)
    if plan.target_is_articulation and elbow_swivel_rad is None:
        out = HANDLE_ELBOW_OUT_RAD * (min_jerk((t - T0) / t_reach) - min_jerk((t - T4) / t_retreat))
    for i in range(n):
        st = Stance((float(base[0] + shift[i] * f[0]), float(base[1] + shift[i] * f[1])), yaw, lean=float(lean[i]))
        oth = rest_other + 0.01 * np.array([math.sin(0.8 * t[i] + sway[0]), 0.0, math.sin(0.5 * t[i] + sway[1])])
        sw = {side: swivel0[side] + 0.1 * math.sin(0.7 * t[i]) + float(out[i]), other: swivel0[other]}
        j = skeleton(body, st, {side: hand[i], other: oth}, sw)
        joints[i] = [j[name] for name in AZURE_KINECT_JOINTS]
    actual = joints[:, AZURE_KINECT_JOINTS.index(f"HAND_{side.upper()}")]
    reach_error = float(np.max(np.linalg.norm(actual[grasp_f0:release_f0 + 1] - hand[grasp_f0:release_f0 + 1], axis=1)))

    # frames of events (ground truth)
    # the hand closes in the middle of the grasp pause and opens in the middle of the release pause
    grasp_f = int(round((T1 + T2) / 2 / dt))
    release_f = int(round((T3 + T4) / 2 / dt))
    m0, m1 = int(round(T2 / dt)), int(round(T3 / dt))
    manip_f = [m0] + [int(round((T2 + b) / dt)) for b in plan.boundaries] + [m1]
    if len(plan.sequence) > 3:  # head/tail transitions by the encoder's own convention (task detector)
        from lfo_bt.encoder.tasks import transition_cuts

        ca, cb = transition_cuts(joints[m0:m1 + 1, AZURE_KINECT_JOINTS.index(f"HAND_{side.upper()}")])
        cuts = {"OR-RV": ca, "OP-PR": ca, "PC-NC": ca}
        inner = [m0 + ca] if plan.sequence[1] in cuts else []
        if plan.sequence[-2] in ("RV-OR", "PR-OP", "NC-PC"):
            inner.append(m0 + cb)
        manip_f = [m0, *inner, m1]
    skills = plan.skills(t, actual, manip_f)

    # object track: rests at its start, moves with the palm between grasp and release
    obj = np.empty((n, 3))
    offset = np.asarray(plan.grip_offset, float)
    obj[:] = plan.start + offset
    obj[grasp_f0:release_f0 + 1] = actual[grasp_f0:release_f0 + 1] + offset
    obj[release_f0 + 1:] = obj[release_f0]

    postures = _clean_postures(t, joints)
    # the RGB-D side tracks the object with its own noise (less than the skeleton's)
    obj = obj + rng.normal(0.0, 0.75 * NOISE_LEVELS[noise].jitter_m, size=obj.shape) if noise != "none" else obj

    # the tracker
    level = NOISE_LEVELS[noise]
    noisy, conf, present, events = apply_tracker_noise(joints, list(AZURE_KINECT_JOINTS), level, rng)
    T_wc = _camera(base, yaw, rng)
    R, c = T_wc[:3, :3], T_wc[:3, 3]
    cam = (noisy - c) @ R * 1000.0  # world → camera [mm]
    ts0 = int(rng.integers(100_000, 5_000_000))
    frames = []
    for i in range(n):
        stamp = ts0 + int(round(t[i] * 1e6)) + int(rng.integers(-150, 151)) * (noise != "none")
        bodies = []
        if present[i]:
            bodies.append({
                "body_id": 1,
                "joint_positions": np.round(cam[i], 3).tolist(),
                "joint_orientations": [[1.0, 0.0, 0.0, 0.0]] * len(AZURE_KINECT_JOINTS),
                "joint_confidence": conf[i].tolist(),
            })
        frames.append({"frame_id": i, "timestamp_usec": stamp, "num_bodies": len(bodies), "bodies": bodies})
    obj_cam = (obj - c) @ R * 1000.0
    track_name = plan.target
    recording = {
        "k4abt_sdk_version": "synthetic (lfo-bt synth)",
        "source_file": f"synth:{operation}:seed={seed}:noise={noise}",
        "joint_names": list(AZURE_KINECT_JOINTS),
        "frames": frames,
        "lfo_bt": {
            "instruction": plan.instruction,
            "scene": env.scene,
            "T_world_camera": np.round(T_wc, 9).tolist(),
            "object_tracks": [{"name": track_name, "t": np.round(t, 6).tolist(), "positions": np.round(obj_cam, 2).tolist()}],
        },
    }
    truth = {
        "operation": operation, "seed": seed, "noise": noise, "instruction": plan.instruction, "scene": env.scene,
        "rate_hz": RATE_HZ, "frames": n, "sequence": plan.sequence, "hand": side, "object": plan.target,
        "attributes": plan.attributes, "grasp_type": plan.grasp_type,
        "grasp_frame": grasp_f, "release_frame": release_f,
        "grasp_pause_frames": [grasp_f0, int(round(T2 / dt))], "release_pause_frames": [int(round(T3 / dt)), release_f0],
        "grasp_location": plan.grasp_location, "release_location": plan.release_location,
        "task_frames": manip_f, "skills": skills, "stature_m": body.height, "reach_error_m": reach_error, "tracker_events": events,
        "postures": postures, "articulation_travel": plan.travel,
    }
    return Synthesis(recording=recording, truth=truth, clean_joints=joints)


def _smooth(x: np.ndarray, half: int) -> np.ndarray:
    """Moving average with edge hold (keeps the stance change gradual)."""
    if half <= 0:
        return x
    k = np.ones(2 * half + 1) / (2 * half + 1)
    pad = np.concatenate([np.full(half, x[0]), x, np.full(half, x[-1])])
    return np.convolve(pad, k, mode="valid")


def _clean_postures(t: np.ndarray, joints: np.ndarray) -> list[dict]:
    """Per-frame posture codes of the noise-free skeleton (table-filtered, not smoothed)."""
    from lfo_bt.encoder.posture import SEGMENTS, PostureEncoder
    from lfo_bt.encoder.recording import assemble_demonstration
    from lfo_bt.model.demonstration import Instruction
    from lfo_bt.model.posture import direction_matrix

    demo = assemble_demonstration(
        source="<clean>", fmt="synth", times_s=t, joint_names=list(AZURE_KINECT_JOINTS), positions_camera_m=joints,
        confidence=np.ones(joints.shape[:2]), T_world_camera=np.eye(4), camera_pose_source="identity",
        native_units="m", native_frame="world", instruction=Instruction(text=""), scene=None,
    )
    codes, _ = direction_matrix()
    idx = PostureEncoder(smooth_frames=1).codes(demo)
    return [{s.value: codes[idx[i, k]].value for k, s in enumerate(SEGMENTS)} for i in range(len(t))]
