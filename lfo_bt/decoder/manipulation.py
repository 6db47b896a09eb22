"""Physical actions shared by the built-in task behaviours, written as blocking scripts.

Each function is called from a :class:`lfo_bt.decoder.behaviour.TaskBehaviour` script
and plans from the world at the moment it is called.  Grasp geometry follows what was
measured on the G1's Dex3 hands (``shared/G1-NOTES.md``): side grasps with the palm
frame's x axis along the fingers, y the palm normal (fingers curl toward +y on the right
hand, −y on the left), z the spread axis up; a cup's centre sits at ``GRASP_POINT_CUP`` in
the palm frame and a bar handle at ``GRASP_POINT_BAR``.  The hand reaches its pre-grasp
pose already oriented, and only then moves straight in (moving and rotating at once near
an object swept the fingers through it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.errors import TaskFailure
from lfo_bt.errors import PlanningError
from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP, PALM_NORMAL, HandTarget, PostureTarget
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, SEGMENT_POINT_FRAMES
from lfo_bt.motion.primitives import arc_poses, line_poses, rotation_about, waypoint_poses
from lfo_bt.motion.timing import time_parameterize

__all__ = ["GraspPlan", "grasp_plan", "grasp_point", "reach_and_grasp", "open_and_retreat", "move_until_contact"]

PRE_GRASP_DISTANCE = 0.10  # [m] back along the approach axis
BLOCKED = 0.08  # [rad] an approach that ends this far behind its targets was blocked
CLEARANCE = 0.06  # [m] the pre-grasp is reached via a point this much above it
MAX_YAW = 0.8  # [rad] hand yaw toward the target, from the shoulder


@dataclass(frozen=True)
class GraspPlan:
    """Where the tool point goes and how it gets there [world]."""

    side: str
    body: str
    T_goal: np.ndarray  # 4×4 tool pose at the grasp
    p_palm_tool: tuple[float, float, float]
    approach: np.ndarray  # unit direction of the final straight motion


#: Where a bar handle sits in the palm frame [m] (G1-NOTES; ``scenes.kitchen.scripted``).
HANDLE_POINT = GRASP_POINT_BAR
HANDLE_YAW = 0.3  #: [rad] hand yaw at a handle, fingers toward the midline (wrist limits)
HANDLE_APPROACH = 0.16  #: [m] straight approach to a handle along the fingers
HANDLE_HEIGHT = (0.09, 0.52)  #: grasp a bar this far above its lower end [m], at most this share of its length


def grasp_point(ctx, side: str, obj: str) -> tuple[float, float, float]:
    """The palm-frame tool point that holds ``obj``: where it was grasped, else a handle's
    bar or a cup-like body's centre."""
    held = ctx.tool_points.get((side, obj))
    if held is not None:
        return held
    return tuple(HANDLE_POINT[side] if ctx.is_articulation(obj) else GRASP_POINT_CUP[side])


def _shoulder_xy(ctx, side: str) -> np.ndarray:
    kin = ctx.primitives.ik.kin
    kin.set_q(ctx.commanded_q())
    return kin.T_world_frame(SEGMENT_POINT_FRAMES[side][0])[:3, 3][:2]


def handle_point(ctx, articulation: str) -> np.ndarray:
    """Where on its bar a handle is grasped, now: its area is where the bar is when closed,
    and an open door or drawer has carried it along the joint."""
    art = ctx.environment.articulation(articulation)
    area = ctx.environment.area(art.handle_area)
    value = ctx.world().articulations[art.name].value
    c = np.asarray(area.center, float)
    c[2] = area.center[2] - area.size[2] / 2 + min(HANDLE_HEIGHT[0], HANDLE_HEIGHT[1] * area.size[2])
    a = np.asarray(art.axis, float)
    if art.kind == "prismatic":
        return c + a * value
    o = np.asarray(art.anchor, float)
    return o + rotation_about(a, value) @ (c - o)


#: The tool point stays this high above the surface an object rests on, so the lowest
#: finger of a side grasp clears it [m].
FINGER_CLEARANCE = 0.032
#: An object whose centre is less than this above its surface is flat: grasped from above [m]
#: (the 7 cm sponge: 3.5 cm; the cup: 4.5 cm).
FLAT = 0.04
FLAT_NORMAL_OFFSET = 0.043  #: [m] a flat object's centre from the palm plane: a 4 cm block just off the palm's face (±2.1 cm)
#: A flat object is grasped with the palm origin (the spread axis' middle, where the thumb
#: is) this high above its surface: the palm reaches 4.4 cm below it, so it clears the
#: surface by 1 cm, room to press deeper [m].
FLAT_PALM_HEIGHT = 0.054
#: [m] a flat object's centre along the fingers: its rear end (4.5 cm back) clears the thumb
#: (at 3.4 cm) even turned 0.3 rad against the hand; the curled fingers reach round its far side
FLAT_ALONG = 0.095
#: A flat object is approached from above this much farther from the palm plane, then the
#: hand closes the gap sideways (coming down at the final offset, the lateral tracking error
#: of the arm landed the palm on the object's top) [m].
FLAT_SIDE_GAP = 0.015
FLAT_YAW = (0.0, 0.2)  #: [rad] range of a flat object's grasp yaw (left hand, the right's is mirrored: fingers a little outward, the forearm away from the shelf); the gap covers the rest of the object's own yaw


def grasp_plan(ctx, side: str, obj: str, surface_z: float | None = None) -> GraspPlan:
    """Grasp pose for ``obj`` as it is now, the hand yawed toward it from the shoulder (a
    natural reach that keeps the wrist off its limits).  A flat object is taken from above,
    the palm vertical beside it and the fingers along its long side: the palm origin
    :data:`FLAT_PALM_HEIGHT` above ``surface_z`` [m] (the palm clears the surface), the object
    :data:`FLAT_NORMAL_OFFSET` off the palm plane and :data:`FLAT_ALONG` along the fingers."""
    w = ctx.world()
    body = ctx.body_of(obj)
    flat = False
    if ctx.is_articulation(obj):
        p = handle_point(ctx, obj)
    elif obj in w.objects:
        p = np.asarray(w.objects[obj].position, float)
        if surface_z is not None:
            flat = p[2] - surface_z < FLAT
            p[2] = surface_z + FLAT_PALM_HEIGHT if flat else max(p[2], surface_z + FINGER_CLEARANCE)
    else:
        raise TaskFailure(f"{obj} is not in the scene")
    if ctx.is_articulation(obj):
        yaw = -HANDLE_YAW if side == "right" else HANDLE_YAW  # fingers toward the body's midline
    else:
        d = p[:2] - _shoulder_xy(ctx, side)
        yaw = float(np.clip(math.atan2(d[1], d[0]), -MAX_YAW, MAX_YAW))
        if flat:  # fingers along the block's long side, the way nearest the natural reach
            ax = np.asarray(w.objects[obj].rotation, float)[:2, 0]
            a = math.atan2(ax[1], ax[0])
            a = (a - yaw + math.pi / 2) % math.pi - math.pi / 2 + yaw
            # nearly straight ahead: turned toward the midline, the wrist end of the palm
            # swings out toward whatever stands beside the object (the shelf by the sponge)
            lo, hi = FLAT_YAW if side == "left" else (-FLAT_YAW[1], -FLAT_YAW[0])
            yaw = float(np.clip(a, lo, hi))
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
        point = (FLAT_ALONG, math.copysign(FLAT_NORMAL_OFFSET, point[1]), point[2])
    return GraspPlan(side, body, T, point, approach)


def reach_and_grasp(ctx, task, progress=lambda m: None) -> GraspPlan:
    """Open, reach the pre-grasp pose (via a point above it when coming from below),
    approach straight in, close until the object is pinched and the fingers stall."""
    s = task.skill
    side = s.hand
    area = ctx.environment.area(s.location)
    plan = grasp_plan(ctx, side, s.object, surface_z=area.center[2] - area.size[2] / 2)
    prims = ctx.primitives
    T_pre = plan.T_goal.copy()
    T_pre[:3, 3] -= PRE_GRASP_DISTANCE * plan.approach
    T_side = None
    if plan.approach[2] < -0.9:  # a flat object from above: come down beside it, then close the gap
        normal = plan.T_goal[:3, :3] @ np.asarray(PALM_NORMAL[side], float)
        T_pre[:3, 3] -= FLAT_SIDE_GAP * normal
        T_side = plan.T_goal.copy()
        T_side[:3, 3] -= FLAT_SIDE_GAP * normal
    T_via = T_pre.copy()
    T_via[2, 3] += CLEARANCE
    here = ctx.tool_pose(side, plan.p_palm_tool)[:3, 3]
    via = [T_via] if here[2] < T_via[2, 3] - 0.01 else []
    progress("to pre-grasp")
    if ctx.is_articulation(s.object):
        # a handle is reached through free space, turning the hand on the way, and only the
        # straight approach is a Cartesian line (moving and turning at once near the bar
        # swept the fingers through it)
        r = prims.approach(side, plan.T_goal, plan.approach, HANDLE_APPROACH, plan.p_palm_tool, free_space=True)
        if not r:
            raise TaskFailure(r.reason)
    else:
        ctx.move(side, [*via, T_pre], plan.p_palm_tool, "to pre-grasp", task=task)
        progress(f"approach {s.object}")
        # near contact the arm keeps the shape it reached with (the IK stays close to its warm
        # start); a posture target here would re-shape the arm while the fingers close in
        approach = [*([T_side] if T_side is not None else []), plan.T_goal]
        r = ctx.move(side, approach, plan.p_palm_tool, f"approach {s.object}", speed=0.5, settle=0.2, step=0.007)
        if r.detail.get("tracking_error", 0.0) > BLOCKED:
            # the arm did not follow: something the IK does not know (furniture) is in its way.
            # Back up and come again with the elbow tucked in, the way a person reaches past
            # a shelf; the real contacts decide again.
            ctx.notes.setdefault("regrasp", []).append(f"{s.object}: approach blocked ({r.detail['tracking_error']:.2f} rad behind)")
            progress(f"approach {s.object} blocked; again with the elbow in")
            tucked = [PostureTarget(side, "place-low", "place-low", weight=ctx.posture_weight)]
            ctx.move(side, [T_via], plan.p_palm_tool, "back up", speed=0.5, tolerance=0.01)
            q0 = ctx.commanded_q()
            try:  # one IK solve with the elbow in, then a joint-space move there (free space above the object)
                res = prims.ik.solve([HandTarget.from_pose(side, T_pre, plan.p_palm_tool)], tucked, q_start=dict(zip(CONTROLLED_JOINTS, q0)))
            except PlanningError as exc:
                raise TaskFailure(f"approach {s.object} blocked, and no pre-grasp with the elbow in: {exc}") from None
            ctx.execute(np.vstack([q0, (q0 + res.q_array) / 2, res.q_array]), "to pre-grasp, elbow in", speed=0.5)
            ctx.move(side, approach, plan.p_palm_tool, f"approach {s.object}", speed=0.5, settle=0.2, step=0.007)
    progress(f"closing on {s.object}")
    r = prims.grasp(side, plan.body)
    if not r:
        raise TaskFailure(r.reason)
    ctx.held[side] = s.object
    ctx.tool_points[(side, s.object)] = plan.p_palm_tool
    ctx.active_hand = side
    ctx.grasp_positions[s.object] = np.asarray(ctx.world().objects[s.object].position if s.object in ctx.world().objects else plan.T_goal[:3, 3], float)
    progress(r.reason)
    return plan


def open_and_retreat(ctx, side: str, obj: str, retreat: float = 0.10, progress=lambda m: None) -> None:
    """Open the hand until it touches ``obj`` no more, then back out along the palm's x
    axis (the way it came in) and up a little, keeping the palm level."""
    body = ctx.body_of(obj)
    progress(f"letting go of {obj}")
    r = ctx.primitives.release(side, body, timeout=1.5)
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
        # off a handle: first sideways off the bar (backing out along the fingers drags a
        # drawer open again with the thumb), then back; beside a wide-open door the arm is
        # near its limits, so shorter ways out are tried after that
        away = T.copy()
        away[:3, 3] -= 0.04 * normal
        back = away.copy()
        back[:3, 3] -= 0.05 * T[:3, 0]
        straight = T.copy()
        straight[:3, 3] -= 0.06 * T[:3, 0]
        for path in ([away, back], [away], [straight]):
            try:
                ctx.move(side, path, (0.0, 0.0, 0.0), "retreat", speed=0.7, tolerance=0.012)
                return
            except TaskFailure as exc:
                ctx.notes.setdefault("retreat_failed", []).append(str(exc)[:200])
        if body in ctx.world().hands[side].bodies:
            raise TaskFailure(f"cannot take the {side} hand off {obj}: {ctx.notes['retreat_failed'][-1]}")
        return
    away = T.copy()  # first off the object along the palm normal, so open fingertips cannot drag it
    away[:3, 3] += -0.04 * normal + np.array([0.0, 0.0, 0.02])
    back = away.copy()
    back[:3, 3] += -retreat * T[:3, 0]
    try:
        ctx.move(side, [away, back], (0.0, 0.0, 0.0), "retreat", speed=0.7, tolerance=0.005)
    except TaskFailure:  # not all the way back (e.g. next to a joint limit): off the object is enough
        ctx.move(side, [away], (0.0, 0.0, 0.0), "retreat", speed=0.7, tolerance=0.01)


def move_until_contact(ctx, side: str, obj: str, axis: Sequence[float], max_distance: float, what: str,
                       speed: float = 0.25, min_force: float = 1.0) -> float:
    """Move the held ``obj`` along ``axis`` until it presses on a surface with at least
    ``min_force`` [N] (its contact with anything but the hands, read from the world).
    Returns the distance the object travelled [m]."""
    point = grasp_point(ctx, side, obj)
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    T0 = ctx.tool_pose(side, point)
    T1 = T0.copy()
    T1[:3, 3] += a * max_distance
    start = np.asarray(ctx.world().objects[obj].position, float)
    touched: dict[str, float] = {}

    def contact(w) -> str | None:
        f = surface_force(w, obj)
        if f >= min_force:
            touched["force"] = f
            return "contact"
        return None

    Q = ctx.plan(side, line_poses(T0, T1, 0.005)[1:], point, what=what, orientation="upright")
    try:
        ctx.execute(Q, what, guard=contact, speed=speed, settle=0.0)
    except TaskFailure:
        if "force" not in touched:  # the guard's stop is the contact we wanted
            raise
    if "force" not in touched:
        raise TaskFailure(f"{what}: no surface within {max_distance * 100:.0f} cm along {tuple(round(float(x), 2) for x in a)}")
    moved = float(np.dot(np.asarray(ctx.world().objects[obj].position) - start, a))
    bodies = sorted(ctx.world().object_contacts.get(obj, {}))
    ctx.notes.setdefault("contacts", []).append({"what": what, "object": obj, "force_N": touched["force"], "on": bodies, "moved_m": moved, "t": ctx.time()})
    return moved


# --- articulations: doors (revolute) and drawers (prismatic) ---------------------------------


_PART = {"revolute": "a hinged part", "prismatic": "a sliding part"}


def held_articulation(ctx, kind: str, task_type: str) -> tuple[str, str, object]:
    """(side, articulation name, its environment entry) of the handle the active hand holds,
    which must be of ``kind`` (revolute / prismatic) for ``task_type``."""
    side = ctx.active_hand
    name = ctx.held_object(side)
    if name is None or not ctx.is_articulation(name):
        raise TaskFailure(f"the {side} hand holds no handle (holding {name or 'nothing'})")
    art = ctx.environment.articulation(name)
    if art.kind != kind:
        raise TaskFailure(f"{task_type} needs {_PART[kind]}; {name} is {art.kind}")
    return side, name, art


def articulation_aim(task, world, context) -> tuple[str, float, dict] | None:
    """For a postcondition: (name, joint value now, what the task's behaviour aimed at —
    its ``task_state``) of the held handle, or None if the behaviour never ran."""
    st = context.task_state.get(id(task))
    name = context.held_object(context.active_hand)
    if st is None or name not in world.articulations:
        return None
    return name, world.articulations[name].value, st


def share_reached(st: dict, value: float) -> float:
    """How much of the aimed-at motion (``start`` → ``target``) the joint made (1 = all)."""
    want = st["target"] - st["start"]
    return 1.0 if abs(want) < 1e-9 else (value - st["start"]) / want


def articulation_feedback(ctx, name: str, target: float | None = None) -> str:
    a = ctx.world().articulations[name]
    if a.kind == "revolute":
        now = f"{math.degrees(a.value):.0f}°"
        return f"{name} {now}" + (f"/{math.degrees(target):.0f}°" if target is not None else "")
    now = f"{a.value * 100:.0f}"
    return f"{name} {now}" + (f"/{target * 100:.0f} cm" if target is not None else " cm")


def hinge_on_site(ctx, art, center, hinge_axis) -> tuple[np.ndarray, np.ndarray, float]:
    """The hinge to turn about: the taught one, snapped to the scene's joint when it is
    within 5 cm and 10° of it (the environment model is measured for this reset; the
    demonstration's estimate carries its fitting error).  Returns (point, axis, sign) where
    ``sign`` maps an angle about the taught axis onto the joint's coordinate."""
    c, a = np.asarray(center, float), np.asarray(hinge_axis, float)
    o, ja = np.asarray(art.anchor, float), np.asarray(art.axis, float)
    sign = 1.0 if float(a @ ja) >= 0 else -1.0
    off = (c - o) - ja * float((c - o) @ ja)
    if np.linalg.norm(off) < 0.05 and abs(float(a @ ja)) > math.cos(math.radians(10)):
        return o, ja, sign
    return c, a, sign


HAND_TURN = 0.6  #: the hand's rotation about the hinge, per radian of door rotation
FOLLOW_SLIP = 0.04  #: [m] the hand may drift this far from the handle before the part "does not follow"


def _follows(ctx, side: str, name: str, point):
    """A guard: the handle moves with the hand.  The measured tool point is compared with
    where the handle is now (from the joint's measured value); if they part by more than
    :data:`FOLLOW_SLIP` beyond their offset at the start, the door or drawer is locked or
    blocked, or the grip slipped — stop before the arm strains against it."""
    offset0 = ctx.measured_tool_pose(side, point)[:3, 3] - handle_point(ctx, name)

    def check(w) -> str | None:
        d = ctx.measured_tool_pose(side, point)[:3, 3] - handle_point(ctx, name) - offset0
        slip = float(np.linalg.norm(d))
        return None if slip < FOLLOW_SLIP else f"the {name} does not follow the hand ({slip * 100:.1f} cm off its handle): locked or blocked?"

    return check



def _drive_handle(ctx, side: str, name: str, point, poses, target: float, what: str, progress, speed: float) -> None:
    """Stream the hand along ``poses`` until the joint of ``name`` reads ``target``; stop
    early (a failure) if the part does not follow the hand."""
    value = ctx.world().articulations[name].value
    reached = (lambda v: v >= target) if target > value else (lambda v: v <= target)
    follows = _follows(ctx, side, name, point)
    hit: list[bool] = []

    def guard(w) -> str | None:
        progress(articulation_feedback(ctx, name, target))
        if reached(w.articulations[name].value):
            hit.append(True)
            return "reached"
        return follows(w)

    Q = ctx.plan(side, poses, point, what=what, tolerance=0.004)
    try:
        ctx.execute(Q, what, guard=guard, speed=speed, settle=0.1)
    except TaskFailure:
        if not hit:  # stopped because the target was reached: that is success
            raise
    progress(articulation_feedback(ctx, name, target))


def turn_handle(ctx, side: str, name: str, center, axis, target: float, what: str, progress, speed: float = 0.6) -> None:
    """Carry the held handle about the hinge (``center``, ``axis`` in the joint's sense) until
    the joint reads ``target`` [rad]; the door's measured angle ends the motion."""
    sweep = target - ctx.world().articulations[name].value
    if abs(sweep) < math.radians(0.5):
        return
    point = grasp_point(ctx, side, name)
    T0 = ctx.tool_pose(side, point)
    # the hand turns less than the door (it rotates about the bar), keeping the wrist in range
    poses = arc_poses(T0, center, axis, sweep + math.copysign(math.radians(2), sweep), step=0.01, turn=HAND_TURN)[1:]
    _drive_handle(ctx, side, name, point, poses, target, what, progress, speed)


def slide_handle(ctx, side: str, name: str, direction, target: float, what: str, progress, speed: float = 0.6) -> None:
    """Carry the held handle along the rail until the joint reads ``target`` [m];
    ``direction`` (the demonstrated one, world) must run along the rail."""
    art = ctx.environment.articulation(name)
    travel = target - ctx.world().articulations[name].value
    if abs(travel) < 0.003:
        return
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    ja = np.asarray(art.axis, float)
    along = float(d @ ja)
    if abs(along) < 0.5:
        raise TaskFailure(f"{what}: the demonstrated direction is {math.degrees(math.acos(min(1, abs(along)))):.0f}° off the {name}'s rail")
    point = grasp_point(ctx, side, name)
    T0 = ctx.tool_pose(side, point)
    T1 = T0.copy()
    T1[:3, 3] += ja * (travel + math.copysign(0.01, travel))
    _drive_handle(ctx, side, name, point, line_poses(T0, T1, 0.008)[1:], target, what, progress, speed)


# --- hybrid: sliding over a surface with a regulated normal force ---------------------------

#: Admittance gain of the normal-force loop [m/(N s)]: the press depth moves this fast per newton of error.
ADMITTANCE = 0.004
MAX_PRESS = 0.03  #: [m] deepest the tool is commanded below the start height
FORCE_FILTER = 0.3  #: low-pass weight of a new force reading per control period
MAX_TRANSFER = 0.10  #: [m] farthest the held object is slid (pressed) to the demonstrated start of the stroke


def surface_force(world, obj: str) -> float:
    """Normal force between ``obj`` and everything but the hands [N]."""
    return float(sum(world.object_contacts.get(obj, {}).values()))


def wipe(ctx, side: str, obj: str, skill, force_N: float, progress) -> dict:
    """PC-PC: slide ``obj`` over the surface along the demonstrated plane trajectory,
    re-anchored at where the object is now, with a normal-force loop (admittance on the press
    depth along ``skill.axis``) holding ``force_N`` [N].  Returns what was measured: the
    share of the stroke with the force within ±50 % of the target and the share of the
    demonstrated path the object passed within 2 cm of."""
    point = grasp_point(ctx, side, obj)
    u, v = (np.asarray(a, float) for a in skill.plane_axes)
    press = np.asarray(skill.axis, float)
    traj2 = np.asarray(skill.trajectory, float)
    T0 = ctx.tool_pose(side, point)
    here = T0[:3, 3]
    obj0 = np.asarray(ctx.world().objects[obj].position, float)
    # the stroke starts where the demonstration started (``skill.origin``, in the plane, at
    # the height the object is held now) when that is near; the object is first slid there
    # under the same force.  A far origin (another table) re-anchors the stroke at the object.
    to_origin = np.asarray(skill.origin, float) - obj0
    shift = float(to_origin @ u) * u + float(to_origin @ v) * v
    if np.linalg.norm(shift) > MAX_TRANSFER:
        shift = np.zeros(3)
    start = here + shift
    stroke = np.array([start + (p[0] - traj2[0, 0]) * u + (p[1] - traj2[0, 1]) * v for p in traj2])
    demo_obj_path = stroke - here + obj0
    poses = []
    for p in ([start] if np.linalg.norm(shift) > 0.005 else []) + list(stroke):
        T = T0.copy()
        T[:3, 3] = p
        poses.append(T)
    path = waypoint_poses([T0, *poses], step=0.01)[1:]
    Q = ctx.plan(side, path, point, what="stroke", tolerance=0.003)
    # joint-space direction of pressing 1 cm deeper, at the middle of the stroke (the patch
    # is small; one direction serves the whole stroke)
    mid = path[len(path) // 2]
    deeper = mid.copy()
    deeper[:3, 3] += 0.01 * press
    q_mid = ctx.plan(side, [mid], point, what="press direction")[-1]
    q_deep = ctx.plan(side, [mid, deeper], point, what="press direction")[-1]
    D = (q_deep - q_mid) / 0.01
    p = ctx.primitives
    traj = time_parameterize(Q, CONTROLLED_JOINTS, p.velocity_scale * 0.5, p.acceleration_scale * 0.5)
    ctx.planned.append(("stroke", traj.duration, traj.duration + 0.8))
    names = CONTROLLED_JOINTS
    dt = ctx.dt
    depth, f_filt = 0.0, surface_force(ctx.world(), obj)
    forces: list[float] = []
    obj_path: list[np.ndarray] = []
    # press in place for 0.8 s first, then stroke; the loop runs every control period
    t = -0.8
    while t <= traj.duration:
        w = ctx.world()
        f_filt += FORCE_FILTER * (surface_force(w, obj) - f_filt)
        depth = float(np.clip(depth + ADMITTANCE * (force_N - f_filt) * dt, -0.01, MAX_PRESS))
        q, _ = traj.sample(max(t, 0.0))
        ctx.command_hand(side, 1.0)  # keep squeezing: the fingers stall on the sponge at their torque limit
        ctx.command_joints(dict(zip(names, (q + D * depth).tolist())))
        if t >= 0.0:
            forces.append(f_filt)
            obj_path.append(np.asarray(w.objects[obj].position, float))
            progress(f"wiping: {f_filt:.1f}/{force_N:.1f} N, {t / max(traj.duration, 1e-9):.0%}")
        ctx.robot.step()
        t += dt
    # back along the plane's second axis to the line the stroke started on, still in contact:
    # the hand lets go there, away from what stands beyond the patch (the shelf by the
    # sponge left no room to take the hand off it)
    T_end = ctx.tool_pose(side, point)
    back = -float((T_end[:3, 3] - start) @ v) * v
    if np.linalg.norm(back) > 0.01:
        T_back = T_end.copy()
        T_back[:3, 3] += back
        ctx.move(side, [T_back], point, "back to the stroke's start line", speed=0.5, tolerance=0.005)
    f = np.asarray(forces)
    in_band = float(np.mean(np.abs(f - force_N) <= 0.5 * force_N)) if len(f) else 0.0
    P = np.asarray(obj_path)[:, :2]
    cover = [float(np.min(np.linalg.norm(P - q[:2], axis=1))) <= 0.02 for q in _densify(demo_obj_path)]
    return {
        "target_N": force_N,
        "force_in_band": in_band,
        "force_median_N": float(np.median(f)) if len(f) else 0.0,
        "coverage": float(np.mean(cover)) if cover else 0.0,
        "stroke_s": traj.duration,
    }


def _densify(points: np.ndarray, step: float = 0.005) -> np.ndarray:
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out += [a + (b - a) * k / n for k in range(1, n + 1)]
    return np.asarray(out)
