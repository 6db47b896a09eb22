"""Grasping and letting go: the grasp geometry of a hand at an object or a handle, the reach
and close of a grasp, and the open-and-retreat of a release.

Written as blocking scripts called from a :class:`lfo_bt.skills.TaskBehaviour` ``run()``; each
plans from the world at the moment it is called.  Grasp geometry follows what was measured on
the G1's Dex3 hands (``robots/g1/NOTES.md``): side grasps with the palm frame's x axis along
the fingers, y the palm normal (fingers curl toward +y on the right hand, −y on the left), z the
spread axis up; a cup's centre sits at ``GRASP_POINT_CUP`` in the palm frame and a bar handle at
``GRASP_POINT_BAR``.  The hand reaches its pre-grasp pose already oriented, and only then moves
straight in (moving and rotating at once near an object swept the fingers through it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.errors import PlanningError, TaskFailure
from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP, PALM_NORMAL, HandTarget, PostureTarget
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, SEGMENT_POINT_FRAMES, limits_arrays
from lfo_bt.motion.primitives import PrimitiveResult, line_poses, rotation_about

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext
    from lfo_bt.model.environment import Articulation
    from lfo_bt.model.taskmodel import Task

__all__ = [
    "GraspPlan",
    "grasp_plan",
    "grasp_point",
    "handle_point",
    "reach_and_grasp",
    "open_and_retreat",
    "HAND_TURN",
    "Displacement",
    "where_is",
    "relax_arm",
    "opening_direction",
    "flat_grasp_yaw",
]

Progress = Callable[[str], None]

PRE_GRASP_DISTANCE_M = 0.10  # [m] back along the approach axis
BLOCKED_RAD = 0.08  # [rad] an approach that ends this far behind its targets was blocked
VIA_CLEARANCE_M = 0.06  # [m] the pre-grasp is reached via a point this much above it
MAX_REACH_YAW_RAD = 0.8  # [rad] hand yaw toward the target, from the shoulder


@dataclass(frozen=True)
class Displacement:
    """How far a grasp or a release moved what the hand touched: a free object's position
    [m, world] before and after, or an articulation's joint value [rad or m] (``before`` and
    ``after`` then hold one number).  ``moved`` is the distance (a free object's, in 3-D) or
    the joint value's change, in ``unit``."""

    object: str
    before: tuple[float, ...]
    after: tuple[float, ...]
    moved: float
    unit: str  #: "m" | "rad"
    #: [m] a door's handle radius (hinge axis to the grasped point), so ``moved_m`` can say
    #: how far the handle went; 0 for what is not revolute
    radius_m: float = 0.0

    @property
    def moved_m(self) -> float:
        """How far the place the hand held moved [m]: the distance itself, or a door's angle
        times its handle radius (one scale for every object, so releases compare)."""
        return self.moved * self.radius_m if self.unit == "rad" else self.moved

    def note(self) -> dict:
        """The figures as they go into ``ctx.notes`` (and so into ``--report``)."""
        return {"object": self.object, "moved": round(self.moved, 5), "unit": self.unit, "moved_m": round(self.moved_m, 5),
                "before": [round(x, 5) for x in self.before], "after": [round(x, 5) for x in self.after]}


def where_is(ctx: DecoderContext, obj: str) -> tuple[float, ...]:
    """A free object's position [m], or an articulation's joint value [rad or m], now."""
    w = ctx.world()
    if ctx.is_articulation(obj):
        return (float(w.articulations[obj].value),)
    return tuple(float(x) for x in w.objects[obj].position)


def _displacement(ctx: DecoderContext, obj: str, before: tuple[float, ...]) -> Displacement:
    after = where_is(ctx, obj)
    moved = float(np.linalg.norm(np.subtract(after, before)))
    art = ctx.environment.articulation(obj) if ctx.is_articulation(obj) else None
    if art is None or art.kind == "prismatic":
        return Displacement(obj, before, after, moved, "m")
    a = np.asarray(art.axis, float) / np.linalg.norm(art.axis)
    r = handle_point(ctx, obj) - np.asarray(art.anchor, float)
    return Displacement(obj, before, after, moved, "rad", float(np.linalg.norm(r - (r @ a) * a)))


@dataclass(frozen=True)
class GraspPlan:
    """Where the tool point goes and how it gets there [world]; after the grasp, how far
    reaching and closing moved the object (``moved``)."""

    side: str
    body: str
    T_goal: np.ndarray  # 4×4 tool pose at the grasp
    p_palm_tool: tuple[float, float, float]
    approach: np.ndarray  # unit direction of the final straight motion
    moved: Displacement | None = None
    #: a flat object found by touch: how far the hand still advances while closing [m]
    #: (None: :data:`FLAT_ALONG_M` − :data:`FLAT_HELD_ALONG_M`, as planned)
    advance_m: float | None = None
    #: a tall object grasped above its centre (a short one: the open hand must clear its
    #: surface, :data:`FINGER_CLEARANCE_M`): how far its centre lies below the tool point [m,
    #: world z].  The held tool point is moved down by it, so carrying and placing move the
    #: object's centre, not a point above it, where the task model says.
    centre_below_m: float = 0.0


#: Where a bar handle sits in the palm frame [m] (G1-NOTES; ``scenes.kitchen.scripted``).
HANDLE_POINT = GRASP_POINT_BAR
#: The hand's rotation about a hinge, per radian of door rotation: it turns less than the
#: door (it rotates about the bar), keeping the wrist in range.
HAND_TURN = 0.6
HANDLE_YAW_RAD = 0.3  #: [rad] hand yaw at a handle, fingers toward the midline (wrist limits)
HANDLE_APPROACH_M = 0.16  #: [m] straight approach to a handle along the fingers
HANDLE_HEIGHT_M = (0.09, 0.52)  #: grasp a bar this far above its lower end [m], at most this share of its length


#: Where the closed Dex3 hand holds a cup's centre, in the palm frame [m] (measured: the
#: fingers pull a cup from :data:`GRASP_POINT_CUP` 3.1 cm along the fingers and 0.6 cm toward
#: the palm as they close).  The hand reaches the cup with this point on its centre, so closing
#: leaves a resting cup where it stands instead of dragging it into the palm.
HELD_CUP_POINT: dict[str, tuple[float, float, float]] = {"right": (0.054, 0.0456, 0.0), "left": (0.054, -0.0456, 0.0)}


def grasp_point(ctx: DecoderContext, side: str, obj: str) -> tuple[float, float, float]:
    """The palm-frame tool point that holds ``obj``: where it was grasped, else a handle's
    bar or where the closed hand holds a cup-like body's centre."""
    held = ctx.tool_points.get((side, obj))
    if held is not None:
        return held
    return tuple(HANDLE_POINT[side] if ctx.is_articulation(obj) else HELD_CUP_POINT[side])


def _shoulder_xy(ctx: DecoderContext, side: str) -> np.ndarray:
    kin = ctx.primitives.ik.kin
    kin.set_q(ctx.commanded_q())
    return kin.T_world_frame(SEGMENT_POINT_FRAMES[side][0])[:3, 3][:2]


def closed_handle_point(ctx: DecoderContext, art: Articulation) -> np.ndarray:
    """Where the handle's bar is grasped with the joint on its closed stop [m, world]: in its
    area (where the bar is when closed), :data:`HANDLE_HEIGHT_M` up the bar."""
    area = ctx.environment.area(art.handle_area)
    c = np.asarray(area.center, float)
    c[2] = area.center[2] - area.size[2] / 2 + min(HANDLE_HEIGHT_M[0], HANDLE_HEIGHT_M[1] * area.size[2])
    return c


def handle_point(ctx: DecoderContext, articulation: str) -> np.ndarray:
    """Where on its bar a handle is grasped, now: its area is where the bar is when closed,
    and an open door or drawer has carried it along the joint."""
    art = ctx.environment.articulation(articulation)
    value = ctx.world().articulations[art.name].value
    c = closed_handle_point(ctx, art)
    a = np.asarray(art.axis, float)
    if art.kind == "prismatic":
        return c + a * value
    o = np.asarray(art.anchor, float)
    return o + rotation_about(a, value) @ (c - o)


#: The tool point of a side grasp stays this high above the surface an object rests on, so the
#: open hand clears it [m].  Measured on the G1's Dex3 collision model, upright side grasp: the
#: palm link reaches 4.4 cm below the palm origin (the fingers 4.2 cm).  (It was 3.2 cm, "the
#: lowest finger": a grasp aimed lower pressed the palm onto the table with up to 100 N and
#: the arm, held off its target, shoved the cup 1-2 cm as the hand closed; under perception
#: noise, where a tall object is grasped 2 σ lower than it is seen, that was every cup grasp.)
FINGER_CLEARANCE_M = 0.045
#: An object the environment model gives no size is flat (grasped from above) when its centre
#: is less than this above its surface [m] (the 7 cm sponge: 3.5 cm; the 9 cm cup: 4.5 cm).
#: An object with a size is flat when it is lower than it is long (:func:`grasp_plan`).
FLAT_M = 0.04
FLAT_NORMAL_OFFSET_M = 0.043  #: [m] a flat object's centre from the palm plane: a 4 cm block just off the palm's face (±2.1 cm)
#: A flat object is grasped with the palm origin (the spread axis' middle, where the thumb
#: is) this high above its surface: the palm reaches 4.4 cm below it, so it clears the
#: surface by 1 cm, room to press deeper [m].
FLAT_PALM_HEIGHT_M = 0.054
#: [m] a flat object's centre along the fingers: its rear end (4.5 cm back) clears the thumb
#: (at 3.4 cm) even turned 0.3 rad against the hand; the curled fingers reach round its far side
FLAT_ALONG_M = 0.095
#: [m] where the closed hand holds a flat object along the fingers (measured on the sponge:
#: 7.5 cm, its rear end against the thumb); the hand advances the difference while closing
FLAT_HELD_ALONG_M = 0.075
CLOSE_SPEED = 0.15  #: share of the planner's limits while closing on a flat object and advancing
#: A flat object is approached from above this much farther from the palm plane, then the
#: hand closes the gap sideways (coming down at the final offset, the lateral tracking error
#: of the arm landed the palm on the object's top) [m].
FLAT_SIDE_GAP_M = 0.015
FLAT_YAW_RAD = (0.0, 0.2)  #: [rad] range of a flat object's grasp yaw (left hand, the right's is mirrored: fingers a little outward, the forearm away from the shelf); the gap covers the rest of the object's own yaw


#: Under uncertain perception a tall object is grasped this many perception σ lower than it is
#: believed to stand (never below :data:`FINGER_CLEARANCE_M`): measured on the cup at σ = 1 cm,
#: a grasp more than ~1 cm above its centre let it turn out of the thumb on the way (the
#: holding guard's "thumb 0 N"), one below held.
SEEN_LOWER_SIGMAS = 2.0


def _seen_grasp_height(ctx: DecoderContext, z: float) -> float:
    """The grasp height for a tall object believed at height ``z`` [m]: ``z`` itself with exact
    perception, :data:`SEEN_LOWER_SIGMAS` σ lower when the decoder estimates the world
    (:mod:`lfo_bt.skills.estimation`)."""
    estimator = getattr(ctx, "estimator", None)
    return z if estimator is None else z - SEEN_LOWER_SIGMAS * float(estimator.sigma_m)


def _model_size(ctx: DecoderContext, obj: str) -> tuple[float, float, float] | None:
    """The object's bounding box, full edges resting upright (``ObjectInfo.size``) [m], or None."""
    for o in ctx.environment.objects:
        if o.name == obj and o.size is not None:
            return tuple(float(x) for x in o.size)  # type: ignore[return-value]
    return None


def _model_height(ctx: DecoderContext, obj: str) -> float | None:
    """The object's height resting upright, from the environment model's object size
    (``ObjectInfo.size[2]``: static geometry of its model) [m], or None.

    Why: a reading of the height is off by the tracker's error (σ/√2 of bias per coordinate),
    more than the 1 cm between the cup's centre height and the sponge's; at σ = 1 cm a first
    reading up to 1.5 cm off took the sponge for a tall object, grasped from the side, on 10
    of seeds 1–40, and the cup for a flat one on 8 (issue 15)."""
    size = _model_size(ctx, obj)
    return None if size is None else size[2]


def grasp_plan(ctx: DecoderContext, side: str, obj: str, surface_z: float | None = None) -> GraspPlan:
    """Grasp pose for ``obj`` as it is now, the hand yawed toward it from the shoulder (a
    natural reach that keeps the wrist off its limits).  A flat object is taken from above,
    the palm vertical beside it and the fingers along its long side: the palm origin
    :data:`FLAT_PALM_HEIGHT_M` above ``surface_z`` [m] (the palm clears the surface), the object
    :data:`FLAT_NORMAL_OFFSET_M` off the palm plane and :data:`FLAT_ALONG_M` along the fingers."""
    w = ctx.world()
    body = ctx.body_of(obj)
    flat = False
    below = 0.0
    if ctx.is_articulation(obj):
        p = handle_point(ctx, obj)
    elif obj in w.objects:
        p = np.array(w.objects[obj].position, float)  # a copy: the world's belief is not ours to change
        if surface_z is not None:
            height = _model_height(ctx, obj)
            if height is not None:
                # a known object resting on the surface: its centre stands half its height up.
                # Its seen height is off by the tracker's error (σ/√2 of bias per coordinate,
                # ~7 mm at σ = 1 cm), more than the 1 cm between the cup's centre and the
                # sponge's: read raw, it took one cup in five at σ = 1 cm for a flat object,
                # grasped it from above and lost it (bench_run, seeds 1-40)
                p[2] = surface_z + height / 2
            size = _model_size(ctx, obj)
            # flat: lower than it is long (a block lying down, taken from above); a known
            # object is judged by its shape, not by a height line — a 77 mm cup (the kitchen's
            # variation: 76–104 mm) has its centre under 4 cm and was grasped like the sponge,
            # from above, and lost (4 of 20 cups, issue 13)
            flat = size[2] < max(size[0], size[1]) if size is not None else p[2] - surface_z < FLAT_M
            seen_z = p[2] if height is not None else _seen_grasp_height(ctx, p[2])
            centre_z = p[2]
            p[2] = surface_z + FLAT_PALM_HEIGHT_M if flat else max(seen_z, surface_z + FINGER_CLEARANCE_M)
            if not flat and height is not None:
                below = p[2] - centre_z
    else:
        raise TaskFailure(f"{obj} is not in the scene")
    if ctx.is_articulation(obj):
        yaw = -HANDLE_YAW_RAD if side == "right" else HANDLE_YAW_RAD  # fingers toward the body's midline
    else:
        d = p[:2] - _shoulder_xy(ctx, side)
        yaw = float(np.clip(math.atan2(d[1], d[0]), -MAX_REACH_YAW_RAD, MAX_REACH_YAW_RAD))
        if flat:  # fingers along the block's long side, the way nearest the natural reach
            ax = np.asarray(w.objects[obj].rotation, float)[:2, 0]
            a = math.atan2(ax[1], ax[0])
            a = (a - yaw + math.pi / 2) % math.pi - math.pi / 2 + yaw
            # nearly straight ahead: turned toward the midline, the wrist end of the palm
            # swings out toward whatever stands beside the object (the shelf by the sponge).
            # The range is the robot's (its heading: a walking robot stands turned up to 15°)
            yaw = flat_grasp_yaw(ctx, side, a)
    T = np.eye(4)
    T[:3, :3] = rotation_about((0, 0, 1), yaw)
    if ctx.is_articulation(obj):
        art = ctx.environment.articulation(obj)
        if art.kind == "revolute":  # an open door has turned its handle: turn the hand with it
            value = w.articulations[obj].value
            T[:3, :3] = rotation_about(art.axis, HAND_TURN * value) @ T[:3, :3]
    T[:3, 3] = p
    # a tall object is approached fingers first; a flat one from above, fingers and thumb
    # straddling it (coming in sideways, the thumb sweeps over its top and pushes it)
    approach = np.array([0.0, 0.0, -1.0]) if flat else T[:3, 0].copy()
    point = grasp_point(ctx, side, obj)
    if flat:  # against the palm, ahead of the thumb, the fingers curling round its far side
        point = (FLAT_ALONG_M, math.copysign(FLAT_NORMAL_OFFSET_M, point[1]), point[2])
    return GraspPlan(side, body, T, point, approach, centre_below_m=below)


def _heading(ctx: DecoderContext) -> float:
    """The robot's heading [rad, world]: the walking base's yaw (0 on a fixed stand)."""
    b = ctx.world().base
    return float(b.pose[2]) if b is not None else 0.0


def flat_grasp_yaw(ctx: DecoderContext, side: str, aligned: float) -> float:
    """The grasp yaw [rad, world] of a flat object whose long side points along ``aligned``
    [rad]: ``aligned`` clipped to :data:`FLAT_YAW_RAD` about the robot's heading.

    Why the heading: a walking robot stands turned up to 15° (the kitchen variation); in the
    world's frame the range turned the fingers across a sponge that had turned with its table
    (seeds 3, 6, 15 of 1–20: 19–44° across; the stroke pulled it out of the palm, it tilted
    37–73° in the hand).  Turning further toward the sponge's long side where the hand and
    wrist stay clear of the shelf (``lfo_bt.skills.clearance``) was tried and dropped: on the
    fixed stand it broke the release on seed 9 of 1–10."""
    h = _heading(ctx)
    lo, hi = FLAT_YAW_RAD if side == "left" else (-FLAT_YAW_RAD[1], -FLAT_YAW_RAD[0])
    return float(np.clip(aligned, lo + h, hi + h))


#: [m] largest measured-vs-commanded offset of the tool point a flat grasp corrects for
FLAT_CORRECTION_MAX_M = 0.025


def _measured_offset(ctx: DecoderContext, side: str, p_palm_tool) -> np.ndarray:
    """Where the tool point is measured against where it is commanded [m, world], at most
    :data:`FLAT_CORRECTION_MAX_M` long: what a flat grasp's last leg subtracts from its aim."""
    off = ctx.measured_tool_pose(side, p_palm_tool)[:3, 3] - ctx.tool_pose(side, p_palm_tool)[:3, 3]
    n = float(np.linalg.norm(off))
    return off * (FLAT_CORRECTION_MAX_M / n) if n > FLAT_CORRECTION_MAX_M else off


def _flat_close_in(ctx: DecoderContext, side: str, obj: str, T_side: np.ndarray, plan: GraspPlan) -> float:
    """The last two legs of a flat object's grasp from above: down beside it (``T_side``),
    then sideways onto the grasp pose, that leg aimed with the *measured* tool point.
    Returns the larger joint tracking error of the two legs [rad].

    Why: the gap between the palm and a flat object's side is a few millimetres, and the
    arm's hand can stand a centimetre off its kinematic target (measured on the wipe: the
    idle arm leaning on the cabinet twisted the waist 0.03 rad, 9 mm at the palm, toward the
    sponge), so the palm closing the gap shoved the sponge 9 mm before the fingers closed.
    Aiming the last leg with the offset measured at its start lands the palm where planned."""
    p = plan.p_palm_tool
    r1 = ctx.move(side, [T_side], p, f"approach {obj}", speed=0.5, settle=0.2, step=0.007)
    off = _measured_offset(ctx, side, p)
    T = plan.T_goal.copy()
    T[:3, 3] -= off
    ctx.notes.setdefault("grasp_correction_m", []).append([round(float(x), 4) for x in off])
    r2 = ctx.move(side, [T], p, f"approach {obj}", speed=0.5, settle=0.2, step=0.007)
    return max(r1.detail.get("tracking_error", 0.0), r2.detail.get("tracking_error", 0.0))


#: --- a flat object under uncertain perception: found by touch (issue 15) -------------------
#: Under perception noise (``ctx.estimator``) the side gap of the descent beside a flat object
#: grows by this many σ (not more: beyond the sponge's side the shelf leaves 3 cm for the hand)
SEEN_SIDE_GAP_SIGMAS = 0.5
#: ... and the sideways leg goes on up to this many σ past the believed grasp pose, stopping
#: where the hand first feels the object (its side is where the palm meets it).
SEEN_TOUCH_BEYOND_SIGMAS = 3.0
TOUCH_N = 0.1  #: [N] contact force of the hand on the object that counts as touching it
TOUCH_SPEED = 0.15  #: share of the planner's limits while feeling for the object sideways
#: [m] felt on the way down (the object is under the hand): up again and this much farther
#: off its side, or back along the fingers when the thumb felt it (the object is farther back)
SEEN_RETRY_SHIFT_M = 0.015
SEEN_DESCENTS = 3  #: at most this many descents beside a flat object
SEEN_END_BACK_M = 0.003  #: [m] off the object's rear end once the thumb felt it (sideways, it would drag it)
SEEN_LIFT_M = 0.07  #: [m] up off a flat object felt on the way down: the palm's lower edge clears its top


def _touching(ctx: DecoderContext, side: str, body: str) -> Callable:
    """A guard that stops a motion once the ``side`` hand touches ``body`` with at least
    :data:`TOUCH_N` (contacts are felt exactly, whatever the perception's error); what touched
    goes into ``felt["part"]``."""
    felt: dict = {}

    def guard(w) -> str | None:
        h = w.hands[side]
        by = {"palm": h.palm_force_by_body.get(body, 0.0), "thumb": h.thumb_force_by_body.get(body, 0.0),
              "finger": h.finger_force_by_body.get(body, 0.0)}
        if not any(by.values()) and body in h.bodies:  # a backend that cannot tell the parts apart
            by["palm"] = h.force_by_body.get(body, 0.0)
        part = max(by, key=by.get)
        if by[part] >= TOUCH_N:
            felt.update(part=part, force_N=by[part], t=w.time)
            return f"touched {body} with the {part} ({by[part]:.2f} N)"
        return None

    guard.felt = felt  # type: ignore[attr-defined]
    return guard


def _flat_touch_in(ctx: DecoderContext, side: str, obj: str, plan: GraspPlan, progress: Progress) -> tuple[GraspPlan, float]:
    """A flat object's grasp from above when its pose is only seen (perception noise): the
    last legs of :func:`_flat_close_in`, re-estimated by touch.  Returns the plan whose goal is
    where the palm felt the object, and the larger joint tracking error of the legs [rad].

    Why: at σ = 1 cm the sponge is believed ~7 mm off per coordinate (the averaged reading's
    bias), and the palm, planned 3 mm off its side, landed on its top (knocking it over) or
    closed in air; the thumb, 1.6 cm behind its rear end, closed on nothing or twisted it.  Here
    the hand comes down :data:`SEEN_SIDE_GAP_SIGMAS` σ farther off its side; a touch on the way
    down (the object is under the hand) sends it up and farther off — back along the fingers
    when the thumb felt it.  At the bottom the open hand advances along the fingers until the
    thumb, standing out behind the object, feels its rear end (where the closed hand holds it,
    :data:`FLAT_HELD_ALONG_M`), backs off :data:`SEEN_END_BACK_M`, then moves sideways until the
    palm feels its side; the grasp closes from there, advancing what is left
    (``advance_m`` of the returned plan).  Contacts are exact; the noisy pose only aims."""
    sigma = float(ctx.estimator.sigma_m)
    p = plan.p_palm_tool
    R = plan.T_goal[:3, :3]
    normal = R @ np.asarray(PALM_NORMAL[side], float)  # toward the object
    along = R[:, 0]
    gap = FLAT_SIDE_GAP_M + SEEN_SIDE_GAP_SIGMAS * sigma
    shift = np.zeros(3)  # away from where the object was felt on the way down
    err = 0.0
    for attempt in range(SEEN_DESCENTS):
        T_side = plan.T_goal.copy()
        T_side[:3, 3] += shift - gap * normal
        guard = _touching(ctx, side, plan.body)
        try:
            r = ctx.move(side, [T_side], p, f"down beside {obj}", guard=guard, speed=0.5, settle=0.2, step=0.007)
            err = max(err, r.detail.get("tracking_error", 0.0))
            break
        except TaskFailure:
            if not guard.felt:  # type: ignore[attr-defined]
                raise
        part = guard.felt["part"]  # type: ignore[attr-defined]
        ctx.notes.setdefault("touch", []).append({"what": f"down beside {obj}", "part": part, "t": round(ctx.time(), 3)})
        progress(f"felt {obj} under the {part}: again, farther off")
        # the thumb stands behind the object's rear end: felt by it, the object is farther back;
        # felt by the palm or a finger, it is nearer the palm than believed
        shift = shift - SEEN_RETRY_SHIFT_M * (along if part == "thumb" else normal)
        T_up = ctx.tool_pose(side, p)
        T_up[2, 3] += SEEN_LIFT_M
        T_over = plan.T_goal.copy()
        T_over[:3, 3] += shift - gap * normal + np.array([0.0, 0.0, SEEN_LIFT_M])
        ctx.move(side, [T_up, T_over], p, f"up off {obj}", speed=0.5, tolerance=0.005)
    else:
        raise TaskFailure(f"cannot come down beside {obj}: felt it under the hand {SEEN_DESCENTS} times")
    # along the fingers until the thumb (standing out behind the object) feels its rear end:
    # from there, the hand closes in place but for a few millimetres
    T0 = ctx.tool_pose(side, p)
    T_fwd = T0.copy()
    T_fwd[:3, 3] += (FLAT_ALONG_M - FLAT_HELD_ALONG_M + SEEN_TOUCH_BEYOND_SIGMAS * sigma) * along
    guard = _touching(ctx, side, plan.body)
    progress(f"feeling for {obj}'s rear end")
    try:
        ctx.move(side, [T_fwd], p, f"feel for {obj}'s end", guard=guard, speed=TOUCH_SPEED, settle=0.1, step=0.003)
    except TaskFailure:
        if not guard.felt:  # type: ignore[attr-defined]
            raise
    if guard.felt:  # type: ignore[attr-defined]
        T_at = ctx.tool_pose(side, p)
        adv = float((T_at[:3, 3] - T0[:3, 3]) @ along)
        ctx.notes.setdefault("touch", []).append({"what": f"feel for {obj}'s end", "part": guard.felt["part"], "t": round(ctx.time(), 3),  # type: ignore[attr-defined]
                                                  "along_m": round(adv - (FLAT_ALONG_M - FLAT_HELD_ALONG_M), 4)})
        if guard.felt["part"] == "thumb":  # type: ignore[attr-defined]
            T_back = T_at.copy()
            T_back[:3, 3] -= SEEN_END_BACK_M * along
            ctx.move(side, [T_back], p, f"off {obj}'s end", speed=TOUCH_SPEED, settle=0.1, step=0.003)
            shift = shift + (adv - SEEN_END_BACK_M) * along
            advance = SEEN_END_BACK_M
        else:
            shift = shift + adv * along
            advance = max(SEEN_END_BACK_M, FLAT_ALONG_M - FLAT_HELD_ALONG_M - adv)
    else:
        # felt nothing (the thumb passed beside it): back where the closing would start as
        # planned, the thumb's advance while closing kept
        advance = None
    # sideways until felt, aimed with the measured tool point (as _flat_close_in)
    off = _measured_offset(ctx, side, p)
    T_far = plan.T_goal.copy()
    T_far[:3, 3] += shift + SEEN_TOUCH_BEYOND_SIGMAS * sigma * normal - off
    guard = _touching(ctx, side, plan.body)
    progress(f"feeling for {obj}")
    try:
        r = ctx.move(side, [T_far], p, f"feel for {obj}", guard=guard, speed=TOUCH_SPEED, settle=0.1, step=0.003)
        err = max(err, r.detail.get("tracking_error", 0.0))
    except TaskFailure:
        if not guard.felt:  # type: ignore[attr-defined]
            raise
    if not guard.felt:  # type: ignore[attr-defined]
        raise TaskFailure(f"felt no {obj} within {(gap + SEEN_TOUCH_BEYOND_SIGMAS * sigma) * 100:.0f} cm beside the hand")
    T_here = ctx.tool_pose(side, p)
    moved = T_here[:3, 3] - plan.T_goal[:3, 3]
    ctx.notes.setdefault("touch", []).append({"what": f"feel for {obj}", "part": guard.felt["part"], "t": round(ctx.time(), 3),  # type: ignore[attr-defined]
                                              "normal_m": round(float(moved @ normal), 4), "along_m": round(float(moved @ along), 4)})
    return dataclasses.replace(plan, T_goal=T_here, advance_m=advance), err


def _held_centre(plan: GraspPlan) -> tuple[float, float, float]:
    """Where the closed hand holds a tall object's centre, in the palm frame [m]: the tool
    point, moved down (world z, at the grasp's orientation) by :attr:`GraspPlan.centre_below_m`."""
    if plan.centre_below_m <= 1e-6:  # grasped at its centre (the nominal cup: exactly there)
        return plan.p_palm_tool
    p = np.asarray(plan.p_palm_tool, float) + plan.T_goal[:3, :3].T @ np.array([0.0, 0.0, -plan.centre_below_m])
    return (float(p[0]), float(p[1]), float(p[2]))


def _held_point(plan: GraspPlan) -> tuple[float, float, float]:
    """Where the closed hand holds a flat object, in the palm frame [m]."""
    x, y, z = plan.p_palm_tool
    return (FLAT_HELD_ALONG_M, y, z)


def _close_advancing(ctx: DecoderContext, side: str, plan: GraspPlan, advance_m: float | None = None) -> PrimitiveResult:
    """Close on a flat object while the hand moves forward along the fingers by
    :data:`FLAT_ALONG_M` − :data:`FLAT_HELD_ALONG_M`, the closure tied to the measured travel,
    then verify the grip (``Primitives.grasp``, already closed).

    Why: the hand comes down with the object's rear end clear of the thumb; closed in
    place, the curling fingertips hooked its far end and pulled it 2 cm back onto the thumb
    (the wipe's sponge moved 24 mm, ``benchmarks/bench_release.py``).  Advancing the hand as
    the fingers curl brings the thumb to the object instead of the object to the thumb."""
    d = FLAT_ALONG_M - FLAT_HELD_ALONG_M if advance_m is None else advance_m  # (what is left after a felt rear end)
    T0 = ctx.tool_pose(side, (0.0, 0.0, 0.0))
    ahead = T0[:3, 0].copy()
    T1 = T0.copy()
    T1[:3, 3] += d * ahead
    start = np.asarray(ctx.world().palms[side][:3, 3], float)

    def closing(w) -> None:
        travel = float((np.asarray(w.palms[side][:3, 3]) - start) @ ahead)
        ctx.command_hand(side, float(np.clip(travel / d, 0.0, 1.0)))
        return None

    Q = ctx.plan(side, line_poses(T0, T1, 0.002)[1:], (0.0, 0.0, 0.0), what="close, advancing", tolerance=0.002)
    ctx.execute(Q, "close, advancing", guard=closing, speed=CLOSE_SPEED, settle=0.1)
    return ctx.primitives.grasp(side, plan.body, close_time=ctx.dt)


def reach_and_grasp(ctx: DecoderContext, task: Task, progress: Progress = lambda m: None) -> GraspPlan:
    """Open, reach the pre-grasp pose (via a point above it when coming from below),
    approach straight in, close until the object is pinched and the fingers stall.  How far
    all that moved the object (its position, or a handle's joint value, from before the
    reach to the closed grip) is the returned plan's ``moved`` and ``ctx.notes["grasp"]``."""
    s = task.skill
    side = s.hand
    before = where_is(ctx, s.object) if (ctx.is_articulation(s.object) or s.object in ctx.world().objects) else None
    area = ctx.environment.area(s.location)
    surface_z = area.center[2] - area.size[2] / 2
    plan = grasp_plan(ctx, side, s.object, surface_z=surface_z)
    prims = ctx.primitives
    T_pre = plan.T_goal.copy()
    T_pre[:3, 3] -= PRE_GRASP_DISTANCE_M * plan.approach
    T_side = None
    if plan.approach[2] < -0.9:  # a flat object from above: come down beside it, then close the gap
        normal = plan.T_goal[:3, :3] @ np.asarray(PALM_NORMAL[side], float)
        T_pre[:3, 3] -= FLAT_SIDE_GAP_M * normal
        T_side = plan.T_goal.copy()
        T_side[:3, 3] -= FLAT_SIDE_GAP_M * normal
    T_via = T_pre.copy()
    T_via[2, 3] += VIA_CLEARANCE_M
    here = ctx.tool_pose(side, plan.p_palm_tool)[:3, 3]
    via = [T_via] if here[2] < T_via[2, 3] - 0.01 else []
    progress("to pre-grasp")
    if ctx.is_articulation(s.object):
        # a handle is reached through free space, turning the hand on the way, and only the
        # straight approach is a Cartesian line (moving and turning at once near the bar
        # swept the fingers through it); issue 14: reached with the arm shape the person
        # showed on the handle (the grasp task's posture at its end)
        at_handle = ctx.posture_path(task, side, 1, share=(1.0, 1.0), ramp=False)
        r = prims.approach(side, plan.T_goal, plan.approach, HANDLE_APPROACH_M, plan.p_palm_tool, free_space=True,
                           postures=at_handle[0] if at_handle else ())
        if not r:
            raise TaskFailure(r.reason)
    else:
        ctx.move(side, [*via, T_pre], plan.p_palm_tool, "to pre-grasp", task=task)
        progress(f"approach {s.object}")
        # near contact the arm keeps the shape it reached with (the IK stays close to its warm
        # start); a posture target here would re-shape the arm while the fingers close in
        approach = [*([T_side] if T_side is not None else []), plan.T_goal]
        seen = T_side is not None and getattr(ctx, "estimator", None) is not None
        if seen:
            # issue 15: under perception noise, plan again from the belief averaged over the
            # reach, then find the object by touch (exact perception keeps the seen plan)
            plan = grasp_plan(ctx, side, s.object, surface_z=surface_z)
            plan, err = _flat_touch_in(ctx, side, s.object, plan, progress)
        elif T_side is not None:
            err = _flat_close_in(ctx, side, s.object, T_side, plan)
        else:
            err = ctx.move(side, approach, plan.p_palm_tool, f"approach {s.object}", speed=0.5, settle=0.2, step=0.007).detail.get("tracking_error", 0.0)
        if err > BLOCKED_RAD:
            # the arm did not follow: something the IK does not know (furniture) is in its way.
            # Back up and come again with the elbow tucked in, the way a person reaches past
            # a shelf; the real contacts decide again.
            ctx.notes.setdefault("regrasp", []).append(f"{s.object}: approach blocked ({err:.2f} rad behind)")
            progress(f"approach {s.object} blocked; again with the elbow in")
            tucked = [PostureTarget(side, "place-low", "place-low", weight=ctx.posture_weight)]
            ctx.move(side, [T_via], plan.p_palm_tool, "back up", speed=0.5, tolerance=0.01)
            q0 = ctx.commanded_q()
            try:  # one IK solve with the elbow in, then a joint-space move there (free space above the object)
                res = prims.ik.solve([HandTarget.from_pose(side, T_pre, plan.p_palm_tool)], tucked, q_start=dict(zip(CONTROLLED_JOINTS, q0)))
            except PlanningError as exc:
                raise TaskFailure(f"approach {s.object} blocked, and no pre-grasp with the elbow in: {exc}") from None
            ctx.execute(np.vstack([q0, (q0 + res.q_array) / 2, res.q_array]), "to pre-grasp, elbow in", speed=0.5)
            if seen:
                plan, _ = _flat_touch_in(ctx, side, s.object, grasp_plan(ctx, side, s.object, surface_z=surface_z), progress)
            elif T_side is not None:
                _flat_close_in(ctx, side, s.object, T_side, plan)
            else:
                ctx.move(side, approach, plan.p_palm_tool, f"approach {s.object}", speed=0.5, settle=0.2, step=0.007)
    progress(f"closing on {s.object}")
    r = _close_advancing(ctx, side, plan, plan.advance_m) if T_side is not None else prims.grasp(side, plan.body)
    if not r:
        raise TaskFailure(r.reason)
    ctx.held[side] = s.object
    ctx.tool_points[(side, s.object)] = _held_point(plan) if T_side is not None else _held_centre(plan)
    R = ctx.tool_pose(side, (0.0, 0.0, 0.0))[:3, :3]
    ctx.grasp_approaches[(side, s.object)] = tuple(float(x) for x in R.T @ plan.approach)
    ik = ctx.primitives.ik
    if ik.moves_base():
        ik.sync_base()
        ctx.grasp_bases[(side, s.object)] = np.array(ik.kin.base_q(), float)
    ctx.active_hand = side
    ctx.grasp_positions[s.object] = np.asarray(ctx.world().objects[s.object].position if s.object in ctx.world().objects else plan.T_goal[:3, 3], float)
    progress(r.reason)
    if before is None:
        return plan
    moved = _displacement(ctx, s.object, before)
    ctx.notes.setdefault("grasp", []).append(moved.note())
    return dataclasses.replace(plan, moved=moved)


#: Off a released object: first this far along the palm normal, away from it [m] ...
RELEASE_OFF_M = 0.04
RELEASE_RISE_M = 0.02  #: ... and this much up at the same time [m]
RELEASE_BACK_M = 0.10  #: then back along the fingers [m]
HANDLE_BACK_M = 0.05  #: off a handle: back along the fingers after the sideways step [m]
#: Off a handle, the first step's share of the handle's opening direction against −palm
#: normal (1: halfway between; measured on the open fridge, bench_release.py: 0.7 let the
#: fingertips touch the panel, 1.4 the bar; 1.0 moved the door 0.3–0.5°, 2–3 mm at the handle)
HANDLE_OFF_OPENING = 1.0
HANDLE_STRAIGHT_BACK_M = 0.06  #: off a handle, the last way out: straight back [m]
#: [m] off a handle, when every way out jumps a wrist joint between 1 cm samples (an
#: elbow-high arm at the end of a door swing, its wrist near a limit: 0.5-0.7 rad of wrist
#: pitch per cm, issue 14): the sideways way out again in samples this fine, so the wrist
#: turns fast but continuously
FINE_RETREAT_STEP_M = 0.002
FINE_RETREAT_SHARE = 0.6  #: ... and, failing that, only this share of the sideways way out
RELEASE_TIMEOUT_S = 1.5  #: the fingers must have left the object within this [s]
#: A free object is let go while the hand backs out this far the way it came in [m], the
#: fingers opening in step with the hand's measured travel: a closed Dex3 hand holds a cup
#: in the wedge between thumb and palm, and opening in place squeezed it 1.1 cm out along
#: the fingers (the release dragged what it let go of).
OPEN_BACK_M = 0.03
#: A flat object taken from above is let go while the palm backs off its side this far [m],
#: along −palm normal and :data:`FLAT_OPEN_BACK_ALONG` of that back along the fingers
#: (measured on the sponge: 1.6 mm of release displacement, 12 mm opened in place)
FLAT_OPEN_BACK_M = 0.015
FLAT_OPEN_BACK_ALONG = 0.5
OPEN_SPEED = 0.15  #: share of the planner's limits while opening and backing out
#: [N] while the hand opens backing out of a tall free object, a net hand force on it this
#: large along the way out is the fingers dragging it: the hand then opens faster than its
#: travel says, by :data:`RELEASE_DRAG_OPEN_PER_S` of its closure per second.  Measured on the
#: cup (contact forces, exact also under perception noise): opening tied to the travel alone,
#: the curled fingers pulled it 4-8 mm back with the hand on encoded one-shot models (seed-
#: derived demonstrations d00-d09 of ``lfo-bt eval --one-shot pick-carry-place-cup``); servoed
#: on the drag, 2.5-4.6 mm on the same runs (0.15 N gave the same within 0.6 mm)
RELEASE_DRAG_N = 0.3
RELEASE_DRAG_OPEN_PER_S = 3.0
RETREAT_SPEED = 0.7  #: share of the planner's limits while retreating


def open_and_retreat(ctx: DecoderContext, side: str, obj: str, retreat: float = RELEASE_BACK_M, progress: Progress = lambda m: None) -> Displacement:
    """Open the hand until it touches ``obj`` no more, then retreat the way that frees the
    fingers: a free object first along −palm normal (off its side; the open fingertips never
    sweep back across it) and up a little, then back along the fingers; a handle sideways
    off the bar, then back.  Returns how far letting go moved ``obj`` (its position, or the
    joint value, before opening vs after the retreat), also in ``ctx.notes["release"]``."""
    before = where_is(ctx, obj)
    try:
        _open_and_retreat(ctx, side, obj, retreat, progress)
    finally:
        moved = _displacement(ctx, obj, before)
        ctx.notes.setdefault("release", []).append(moved.note())
    return moved


def _open_backing_out(ctx: DecoderContext, side: str, obj: str) -> None:
    """Open the hand while it backs out :data:`OPEN_BACK_M` the way that frees the fingers —
    off a free object opposite to the way the hand came in to grasp it, off a drawer's handle
    sideways (−palm normal: backing along the fingers drags a drawer with the thumb) — the closure
    tied to the measured travel (a blocked arm keeps the hand closed; the plain release
    after this opens it)."""
    c0 = ctx.world().hands[side].closure
    T0 = ctx.tool_pose(side, (0.0, 0.0, 0.0))
    dist = OPEN_BACK_M
    felt = False  # servo the opening on the felt drag (a tall free object: RELEASE_DRAG_N)
    if ctx.is_articulation(obj):
        if ctx.environment.articulation(obj).kind != "prismatic":
            # a door's bar: opening while backing off sideways (with or without the arc's
            # tangent projected out) moved the door more on some seeds and left the hand on
            # the bar on one (benchmarks/bench_release.py): doors keep the plain release
            return
        # off a drawer's bar straight along −normal: 0.3 mm of drawer travel instead of 7.3 mm
        # (rel9) ... and along the drawer's front, not the rail
        back = _off_bar_direction(T0[:3, :3] @ np.asarray(PALM_NORMAL[side], float), opening_direction(ctx, obj),
                                  _drawer_stop(ctx, obj))
        _open_off_rail(ctx, side, obj, back, c0)
        return
    else:
        approach = ctx.grasp_approaches.get((side, obj))
        if approach is None:
            return
        if abs(approach[2]) > 0.5:
            # a flat object taken from above: lifting off would carry it.  Opening in place,
            # the thumb (on the far side, at the rear end) let go before the palm and the
            # fingers' roots did, and they pushed the sponge 1.2 cm out of the hand; backing
            # the palm off its side and a little back along the fingers as they open
            # withdraws what presses last (measured, benchmarks/bench_release.py)
            R = T0[:3, :3]
            back = -(R @ np.asarray(PALM_NORMAL[side], float)) - FLAT_OPEN_BACK_ALONG * R[:, 0]
            back /= np.linalg.norm(back)
            dist = FLAT_OPEN_BACK_M
        else:
            back = -(T0[:3, :3] @ np.asarray(approach, float))
            felt = True
    T1 = T0.copy()
    T1[:3, 3] += dist * back
    start = np.asarray(ctx.world().palms[side][:3, 3], float)

    from lfo_bt.skills.force import hand_force_along  # force imports this module

    body = ctx.body_of(obj)
    state = {"c": c0, "t": ctx.world().time}

    def opening(w) -> None:
        travel = float((np.asarray(w.palms[side][:3, 3]) - start) @ back)
        c = c0 * float(np.clip(1.0 - travel / dist, 0.0, 1.0))
        dt, state["t"] = w.time - state["t"], w.time
        if felt:
            drag = hand_force_along(w, side, back, [body])
            if drag > RELEASE_DRAG_N:  # the fingers pull it along: open faster than the travel says
                c = min(c, state["c"] - RELEASE_DRAG_OPEN_PER_S * c0 * dt)
            c = state["c"] = max(0.0, min(state["c"], c))  # opened faster, it never closes again
        ctx.command_hand(side, c)
        return None

    Q = ctx.plan(side, line_poses(T0, T1, 0.002)[1:], (0.0, 0.0, 0.0), what="open, backing out", tolerance=0.002)
    ctx.execute(Q, "open, backing out", guard=opening, speed=OPEN_SPEED, settle=0.1)


def _drawer_stop(ctx: DecoderContext, obj: str) -> int:
    """Which stop drawer ``obj`` rests against, as read now: −1 its closed stop, +1 its open
    stop, 0 neither (within :data:`RAIL_AT_STOP_M`)."""
    lo, hi = (float(x) for x in ctx.environment.articulation(obj).range)
    v = ctx.world().articulations[obj].value
    return -1 if v - lo < RAIL_AT_STOP_M else 1 if hi - v < RAIL_AT_STOP_M else 0


def _off_bar_direction(palm_normal: np.ndarray, rail: np.ndarray, stop: int = 0) -> np.ndarray:
    """The unit direction [world] a hand backs off a drawer's bar in: sideways, −``palm_normal``,
    without the part along the drawer's ``rail`` (unit, the opening direction) that would move
    the drawer: all of it off its stops, the outward part at its closed stop (``stop`` −1), the
    inward part at its open stop (+1).  A part toward the stop the drawer rests against stays:
    it cannot move the drawer, and outward it takes the fingertips off an open drawer's front.
    A palm facing the front (−normal within 30° of the rail; never so on a bar) keeps −normal.

    Why: the hand takes the bar turned to it as the robot stands, and the robot and the
    cabinet each turn (the kitchen's variation).  With the palm 28° off the rail's normal,
    −normal ran half along the rail (back · rail = +0.48): backing off the bar pulled a shut
    drawer 7 mm open (close-drawer, walking robot, kitchen variation, scene seed 18).  Taken out
    at the open stop too (back · rail = +0.14, open-drawer seed 12), the fingertips, moving along
    the fingers toward the front, kicked the open drawer 18 mm shut."""
    back = -np.asarray(palm_normal, float)
    back = back / np.linalg.norm(back)
    r = np.asarray(rail, float) / np.linalg.norm(rail)
    a = float(back @ r)
    if a * stop > 0.0:  # toward the stop it rests against
        return back
    along = back - a * r
    n = float(np.linalg.norm(along))
    return along / n if n > 0.5 else back


def _rail_hook_floor(ctx: DecoderContext, obj: str, c_side: float) -> float:
    """The least closure a hand hooked on drawer ``obj``'s bar opens to while it backs off
    sideways (:func:`_open_off_rail`): ``c_side`` (:data:`RAIL_SIDE_OPEN` of the grasp's),
    because fingers straightened near an open drawer's front kick it shut; none (0) for a
    drawer at its closed stop (:func:`_drawer_stop`), which a finger can only press onto the
    stop.  Why: held at 40 %, a thumb hooked behind a shut drawer's bar (10 N against the way
    off, the palm 1.3 of its 3 cm off) still caught the bar as the hand then moved out, and
    dragged the drawer 4 mm open (close-drawer, walking robot, kitchen variation, scene seed
    18)."""
    return 0.0 if _drawer_stop(ctx, obj) < 0 else c_side


#: [m/(N·s)] how fast the hand gives way along a drawer's rail per newton it pushes or pulls
#: the drawer with while its fingers open (:func:`_open_off_rail`)
RAIL_ADMITTANCE_M_PER_NS = 0.012
#: [m] farthest the hand gives way along the rail while opening
RAIL_GIVE_MAX_M = 0.03
#: [m/s] how fast the opening hand backs off a drawer's bar
RAIL_OFF_SPEED_M_S = 0.05
#: [N] the hand pulling a drawer's bar this hard along its way off the bar is hooked on it
#: (the thumb behind the bar): the fingers then open faster than the travel says.  Measured
#: (open-drawer, fixed stand, scene seed 520908893, elbow-out arm of ``lfo-bt synth
#: open-drawer --seed 1``): at rest the squeeze's imbalance reads 2 N; hooked, the pull rose to
#: 18 N while the palm moved 1 of the 2.4 cm commanded, the thumb stayed at 74 % closure, and
#: the opening left for after it kicked the drawer 5.4 mm shut
RAIL_HOOK_N = 4.0
#: share of its closure a hand keeps while it backs sideways off a drawer's bar (the rest
#: opens as it moves away from the front, :func:`_open_off_rail`): the fingers struck the front
#: at about 23 % (measured, open-drawer on the fixed stand)
RAIL_SIDE_OPEN = 0.4
#: [m] how far a hand opening off a drawer's bar moves away from the front, along the rail
RAIL_OUT_M = 0.03
#: [m] a drawer read this near a stop rests against it (:func:`_drawer_stop`): the hand's
#: push or pull toward that stop cannot move it
RAIL_AT_STOP_M = 0.002
#: [m/s] moving away from the front, a drawer coming out this fast with the hand is caught on
#: a finger or the thumb: the hand holds there and opens (the joint's velocity, which the
#: perception model passes through exact)
RAIL_DRAG_M_S = 0.005
#: the move away from the front may take this many times its planned duration (held while caught)
RAIL_OUT_PATIENCE = 3


def _open_off_rail(ctx: DecoderContext, side: str, obj: str, back: np.ndarray, c0: float) -> None:
    """Open the hand on a drawer's bar in two legs, giving way along the rail throughout to
    whatever the hand pushes or pulls the drawer with (an admittance on the felt force along
    the rail, :func:`lfo_bt.skills.force.hand_force_along`):

    1. off the bar: back :data:`OPEN_BACK_M` along ``back`` (unit, world; sideways), the
       fingers opening to :data:`RAIL_SIDE_OPEN` of their closure ``c0`` in step with the
       measured travel, and faster while the hand is hooked on the bar (:data:`RAIL_HOOK_N`;
       past :data:`RAIL_SIDE_OPEN` on a shut drawer, :func:`_rail_hook_floor`);
    2. away from the front: :data:`RAIL_OUT_M` along the rail's opening direction while the
       rest of the opening follows; while the drawer comes out with the hand (a thumb still
       caught on the bar, :data:`RAIL_DRAG_M_S`) the hand holds and opens instead.

    Why: uncurling fingertips sit between the bar and the drawer's front.  On one-shot models,
    whose wrist stands a little differently on the bar than the example's, a fingertip
    swung into the front as the hand opened and kicked the drawer 10–13 mm shut
    (``lfo-bt eval --one-shot open-drawer``); the thumb, before it let go, dragged it 2 mm
    open.  A hand that follows the rail's force lets go of a drawer it no longer moves.
    Opened fully beside the bar (one leg, the last quarter in place), the index and middle
    fingers, straightening toward the front, still struck it at about 23 % closure and
    kicked it 1.2–4.6 mm shut (open-drawer, person-derived postures, fixed stand); moved
    diagonally off and out at once, a finger caught the bar's post instead."""
    from lfo_bt.skills.force import FORCE_FILTER, hand_force_along, joint_direction  # force imports this module

    body = ctx.body_of(obj)
    rail = opening_direction(ctx, obj)
    point = (0.0, 0.0, 0.0)
    T0 = ctx.tool_pose(side, point)
    D_back = joint_direction(ctx, side, point, T0, back)
    D_rail = joint_direction(ctx, side, point, T0, rail)
    q0 = np.array([ctx.world().joint_targets[n] for n in CONTROLLED_JOINTS])
    start = np.asarray(ctx.world().palms[side][:3, 3], float)
    n_side = max(1, int(round(OPEN_BACK_M / RAIL_OFF_SPEED_M_S / ctx.dt)))
    n_out = max(1, int(round(RAIL_OUT_M / RAIL_OFF_SPEED_M_S / ctx.dt)))
    give, f_filt = 0.0, hand_force_along(ctx.world(), side, rail, [body])
    c, c_side, out = c0, RAIL_SIDE_OPEN * c0, 0.0
    hook_floor = _rail_hook_floor(ctx, obj, c_side)  # (rel9: a shut drawer's has none)
    for k in range(1, n_side + RAIL_OUT_PATIENCE * n_out + 1):
        w = ctx.world()
        f_rail = hand_force_along(w, side, rail, [body])
        f_back = hand_force_along(w, side, back, [body])
        f_filt += FORCE_FILTER * (f_rail - f_filt)
        # pulling it open (f > 0): give way inward; pushing it shut: outward
        give = float(np.clip(give - RAIL_ADMITTANCE_M_PER_NS * f_filt * ctx.dt, -RAIL_GIVE_MAX_M, RAIL_GIVE_MAX_M))
        if k <= n_side:  # leg 1: off the bar, sideways
            travel = float((np.asarray(w.palms[side][:3, 3]) - start) @ back)
            c_next = c0 - (c0 - c_side) * float(np.clip(travel / OPEN_BACK_M, 0.0, 1.0))
            # a thumb hooked behind the bar holds the hand back (the pull along the way out
            # grows while the travel stalls): open faster than the travel says
            if f_back > RAIL_HOOK_N:
                c_next = max(hook_floor, c - RELEASE_DRAG_OPEN_PER_S * c0 * ctx.dt)
        elif w.articulations[obj].velocity > RAIL_DRAG_M_S:
            # leg 2, the drawer coming out with the hand: a thumb the first leg's opening did not
            # free drags it (9 mm, a closed drawer, close-drawer on the fixed stand): hold, and
            # open.  Only then — opened in place near the front, the fingers kick it shut
            c_next = c - RELEASE_DRAG_OPEN_PER_S * c0 * ctx.dt
        else:  # leg 2: away from the front along the rail, the rest of the opening with it
            out = min(RAIL_OUT_M, out + RAIL_OUT_M / n_out)
            c_next = c_side * (1.0 - out / RAIL_OUT_M)
        c = max(0.0, min(c, c_next))  # opened, it never closes again
        ctx.command_hand(side, c)
        q = q0 + D_back * (OPEN_BACK_M * min(k, n_side) / n_side) + D_rail * (out + give)
        ctx.command_joints(dict(zip(CONTROLLED_JOINTS, q.tolist())))
        ctx.robot.step()
        if k > n_side and out >= RAIL_OUT_M:
            break
    for _ in range(max(1, int(round(0.1 / ctx.dt)))):  # settle, as a streamed motion's end does
        ctx.robot.step()


#: [s] held after the arm's targets are set to where it is, before the fingers open
RELAX_SETTLE_S = 0.15


def relax_arm(ctx: DecoderContext, side: str, settle_s: float = RELAX_SETTLE_S) -> float:
    """Servo the ``side`` arm to zero tension where it is: its joint targets become the measured
    joints (the robot's links are gravity-compensated, so the arm then pushes on nothing), and
    it is held there ``settle_s`` [s].  Returns the arm's largest joint lag behind its targets
    before [rad]: the pull or press it kept on what it held.

    Why (``benchmarks/bench_release.py``): a position-controlled arm that ends a press or a
    pull still has its targets beyond where the object stopped it (the wipe's admittance
    leaves the hand commanded up to 3 cm under the table).  Opened there, the fingers let go
    of an object the arm still loads: the sponge, still pressed, squirted 7–11 mm out of the
    opening hand with the flat back-out below, 1.6–1.8 mm once relaxed; the open fridge's
    door moved 0.6° instead of 0.3–0.5°.
    """
    w = ctx.world()
    arm = [n for n in CONTROLLED_JOINTS if n.startswith(f"{side}_")]
    idx = [CONTROLLED_JOINTS.index(n) for n in arm]
    gap = float(np.max(np.abs(ctx.commanded_q()[idx] - w.q(arm))))
    # a loaded arm can stand a little past a joint's stop (measured: the right shoulder roll
    # after an elbow-high door swing, issue 14); commanded there, every retreat path began
    # outside the limits and its timing failed — command the stop instead
    lim = limits_arrays(arm)
    q = np.clip(w.q(arm), lim["lower"], lim["upper"])
    ctx.command_joints({n: float(v) for n, v in zip(arm, q)})
    for _ in range(max(1, int(round(settle_s / ctx.dt)))):
        ctx.step()
    return gap


def opening_direction(ctx: DecoderContext, articulation: str) -> np.ndarray:
    """The unit direction a handle moves as its articulation opens, now [world]: a drawer's
    axis; a door's arc tangent at the handle, which is the door's outward face normal (a
    point of a hinged panel moves along the panel's normal)."""
    art = ctx.environment.articulation(articulation)
    a = np.asarray(art.axis, float)
    a = a / np.linalg.norm(a)
    if art.kind == "prismatic":
        return a
    t = np.cross(a, handle_point(ctx, articulation) - np.asarray(art.anchor, float))
    return t / np.linalg.norm(t)


#: [m] a retreat off a door's handle may not bring the idle arm or the trunk closer to the
#: panel than this, or than they already are when closer (:func:`_panel_keeper`); the same
#: clearance the swing keeps (:data:`lfo_bt.motion.retarget.PANEL_CLEARANCE_M`)
RETREAT_PANEL_SLACK_M = 0.005  #: [m] ... less this much, for the planner's numerical noise


def _panel_keeper(ctx: DecoderContext, side: str, obj: str) -> Callable[[np.ndarray], str | None] | None:
    """For a door: a check of a planned retreat (joint path ``Q``) that says why it is refused
    (None: accepted) — it brings the robot's trunk or idle arm (the other hand's palm, wrist,
    elbow, fingertips: :func:`lfo_bt.motion.retarget.body_points`) within
    ``PANEL_CLEARANCE_M`` of the panel where it stands now (hinge to handle, at the current
    angle), or, when they are already nearer, nearer than they are.  None for a drawer (its
    front is below the idle arm's reach, and the hand backs off along the rail)."""
    from lfo_bt.motion.retarget import PANEL_CLEARANCE_M, body_points, panel_distance

    art = ctx.environment.articulation(obj)
    if art.kind != "revolute":
        return None
    idle = "left" if side == "right" else "right"
    kin = ctx.primitives.ik.kin
    hinge, axis, edge = np.asarray(art.anchor, float), np.asarray(art.axis, float), handle_point(ctx, obj)

    def distance(row: np.ndarray, names: tuple[str, ...]) -> float:
        kin.set_q(dict(zip(names, row)))
        return panel_distance(body_points(kin, idle), hinge, edge, axis)

    def check(Q: np.ndarray) -> str | None:
        names = ctx.path_joints(Q)
        q_keep, base_keep = kin.q(), kin.base_q()
        try:
            d0 = distance(Q[0], names)
            need = min(PANEL_CLEARANCE_M, d0) - RETREAT_PANEL_SLACK_M
            worst = min(distance(row, names) for row in Q[1:]) if len(Q) > 1 else d0
        finally:  # the planner's model is left as it was, not at the path's last row
            kin.set_q(q_keep)
            if len(base_keep):
                kin.set_base_q(base_keep)
        if worst < need:
            return (f"the {idle} arm or the trunk would come within {worst * 100:.1f} cm of the {obj} panel "
                    f"(from {d0 * 100:.1f} cm; kept: {PANEL_CLEARANCE_M * 100:.0f} cm)")
        return None

    return check


#: [m] a retreat off a drawer's handle may bring no point of the idle arm or the trunk nearer
#: the drawer (in plan: the ray from the handle into the cabinet along the rail) than this
#: less than it already is (:func:`_drawer_keeper`)
RETREAT_DRAWER_SLACK_M = 0.01


def _drawer_keeper(ctx: DecoderContext, side: str, obj: str) -> Callable[[np.ndarray], str | None] | None:
    """For a drawer: a check of a planned retreat (joint path ``Q``) that says why it is refused
    (None: accepted) — it brings a point of the robot's trunk or idle arm
    (:func:`lfo_bt.motion.retarget.body_points`) more than :data:`RETREAT_DRAWER_SLACK_M` nearer
    the drawer than it stands at the path's start.  The drawer is taken, in plan, as the ray
    from its handle into the cabinet along the rail (its front's centre line): the environment
    model knows the handle and the rail, not the drawer's box.  None for a door
    (:func:`_panel_keeper`).

    Why: the released arm's retreat is solved over the waist too, and the waist's turn carries
    the idle arm with it.  Beside a drawer pulled 20 cm out the waist yawed 0.25 rad in the
    retreat and laid the idle left hand on the drawer's side (16.6 N; it pushed the drawer
    12.4 mm shut: open-drawer, walking robot, kitchen variation, scene seed 12).  A refused
    retreat is tried again with the waist held, where the idle arm stays where it is."""
    from lfo_bt.motion.retarget import body_points

    art = ctx.environment.articulation(obj)
    if art.kind != "prismatic":
        return None
    idle = "left" if side == "right" else "right"
    kin = ctx.primitives.ik.kin
    h = handle_point(ctx, obj)[:2]
    inward = -opening_direction(ctx, obj)[:2]
    inward /= np.linalg.norm(inward)

    def distances(row: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
        kin.set_q(dict(zip(names, row)))
        P = body_points(kin, idle)[:, :2] - h
        s = np.clip(P @ inward, 0.0, None)  # along the ray, from the handle into the cabinet
        return np.linalg.norm(P - np.outer(s, inward), axis=1)

    def check(Q: np.ndarray) -> str | None:
        if len(Q) < 2:
            return None
        names = ctx.path_joints(Q)
        q_keep, base_keep = kin.q(), kin.base_q()
        try:
            d0 = distances(Q[0], names)
            nearer = max(float(np.max(d0 - distances(row, names))) for row in Q[1:])
        finally:  # the planner's model is left as it was, not at the path's last row
            kin.set_q(q_keep)
            if len(base_keep):
                kin.set_base_q(base_keep)
        if nearer > RETREAT_DRAWER_SLACK_M:
            return f"the {idle} arm or the trunk would come {nearer * 100:.1f} cm nearer the {obj}"
        return None

    return check


#: [m] how far the idle hand steps away from a door's panel when no way of the released hand
#: off the handle keeps the idle arm clear of it (:func:`_idle_arm_aside`)
IDLE_ASIDE_M = 0.12


def _idle_arm_aside(ctx: DecoderContext, side: str, obj: str) -> bool:
    """Move the idle hand :data:`IDLE_ASIDE_M` away from the door ``obj``'s panel (normal to
    it, toward the side the hand is on; half as far if that is out of reach), the idle arm
    alone.  True when it moved; the reason it could not is in ``notes["retreat_failed"]``."""
    art = ctx.environment.articulation(obj)
    idle = "left" if side == "right" else "right"
    hinge, axis = np.asarray(art.anchor, float), np.asarray(art.axis, float)
    e = handle_point(ctx, obj) - hinge
    n = np.cross(axis, e)
    n /= np.linalg.norm(n)
    T = ctx.tool_pose(idle, (0.0, 0.0, 0.0))
    if float((T[:3, 3] - hinge) @ n) < 0.0:
        n = -n
    for share in (1.0, 0.5):
        aside = T.copy()
        aside[:3, 3] += share * IDLE_ASIDE_M * n
        try:
            ctx.move(idle, [aside], (0.0, 0.0, 0.0), "idle arm aside", speed=RETREAT_SPEED, tolerance=0.02, move_base=False,
                     lock_waist=True)
            ctx.notes.setdefault("idle_aside", []).append({"object": obj, "moved_m": round(share * IDLE_ASIDE_M, 3)})
            return True
        except TaskFailure as exc:
            ctx.notes.setdefault("retreat_failed", []).append(str(exc)[:200])
    return False


def _open_and_retreat(ctx: DecoderContext, side: str, obj: str, retreat: float, progress: Progress) -> None:
    body = ctx.body_of(obj)
    progress(f"letting go of {obj}")
    ctx.notes.setdefault("release_arm_lag_rad", []).append(round(relax_arm(ctx, side), 4))
    _open_backing_out(ctx, side, obj)
    r = ctx.primitives.release(side, body, timeout=RELEASE_TIMEOUT_S)
    if not r and ctx.world().hands[side].thumb_and_finger(body):
        raise TaskFailure(r.reason)
    # an open hand may still rest against the object: backing out separates them, and the
    # release postcondition checks that it did
    ctx.held[side] = None
    ctx.last_released = obj
    T = ctx.tool_pose(side, (0.0, 0.0, 0.0))
    progress("retreat")
    normal = T[:3, :3] @ np.asarray(PALM_NORMAL[side], float)  # toward what the hand held
    if ctx.is_articulation(obj):
        # off a handle: first off the bar and away from the face that carries it (between
        # −palm normal and the way the handle opens, which is that face's outward normal),
        # then back.  Straight sideways off the bar (−palm normal alone) swept the open
        # fingertips across a wide-open door's panel and pushed it 5° shut; backing out
        # along the fingers drags a drawer open again with the thumb.  Beside a wide-open
        # door the arm is near its limits, so shorter ways out are tried after that
        off = -normal + HANDLE_OFF_OPENING * opening_direction(ctx, obj)
        off /= np.linalg.norm(off)
        away = T.copy()
        away[:3, 3] += RELEASE_OFF_M * off
        back = away.copy()
        back[:3, 3] -= HANDLE_BACK_M * T[:3, 0]
        straight = T.copy()
        straight[:3, 3] -= HANDLE_STRAIGHT_BACK_M * T[:3, 0]
        near = T.copy()  # the last way out: fine samples, and only as far off the bar as it goes
        near[:3, 3] += FINE_RETREAT_SHARE * RELEASE_OFF_M * off
        ways = (([away, back], 0.01), ([away], 0.01), ([straight], 0.01), ([away], FINE_RETREAT_STEP_M), ([near], FINE_RETREAT_STEP_M))
        door_clear = _panel_keeper(ctx, side, obj)
        clear = door_clear or _drawer_keeper(ctx, side, obj)  # (rel9: a drawer's check)

        def attempt(lock_waist: bool, move_base: bool) -> bool:
            for path, step in ways:
                try:
                    Q = ctx.plan_move(side, path, (0.0, 0.0, 0.0), "retreat", tolerance=0.012, move_base=move_base, step=step,
                                      lock_waist=lock_waist)
                    why = clear(Q) if clear is not None else None
                    if why is not None:
                        raise PlanningError(f"retreat: {why}")
                    ctx.execute(Q, "retreat", speed=RETREAT_SPEED)
                    if body not in ctx.world().hands[side].bodies:
                        return True
                    # a short way out (the last ones) can leave a fingertip on the bar: go on
                    ctx.notes.setdefault("retreat_failed", []).append(f"retreat: the {side} hand still touches {obj} after it")
                except TaskFailure as exc:
                    ctx.notes.setdefault("retreat_failed", []).append(str(exc)[:200])
            return False

        # Each way out with the arm alone, the waist free, then held: a stepping base beside a
        # wide-open door knocked it with the idle arm, and a waist that turns while the arm backs
        # off carries the idle arm into the panel (measured: the fixed stand's fridge at 70°,
        # scene seed 7, person-derived postures: the waist yawed 0.38 rad in the retreat and the
        # idle hand's fingers came to rest on the door).  Past 90° the waist stands at its limits
        # and every way out of the arm turns it further: the idle arm then first steps aside,
        # away from the panel, and the ways are tried again; last, on a walking robot, the base
        # may step too (the panel check keeps the idle arm clear of the door either way)
        if attempt(False, False) or attempt(True, False):
            return
        if door_clear is not None and _idle_arm_aside(ctx, side, obj) and attempt(False, False):
            return
        if ctx.primitives.ik.moves_base() and attempt(False, True):
            return
        if body in ctx.world().hands[side].bodies:
            raise TaskFailure(f"cannot take the {side} hand off {obj}: {ctx.notes['retreat_failed'][-1]}")
        return
    away = T.copy()  # first off the object along the palm normal, so open fingertips cannot drag it
    away[:3, 3] += -RELEASE_OFF_M * normal + np.array([0.0, 0.0, RELEASE_RISE_M])
    back = away.copy()
    back[:3, 3] += -retreat * T[:3, 0]
    try:
        ctx.move(side, [away, back], (0.0, 0.0, 0.0), "retreat", speed=RETREAT_SPEED, tolerance=0.005)
    except TaskFailure:  # not all the way back (e.g. next to a joint limit): off the object is enough
        ctx.move(side, [away], (0.0, 0.0, 0.0), "retreat", speed=RETREAT_SPEED, tolerance=0.01)


