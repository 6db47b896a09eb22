"""Driving articulations: carrying a held handle along a door's arc or a drawer's rail until
the joint reads its target.

The joint's *measured* value ends the motion, and a guard stops the pull when the part does
not follow the hand (locked, blocked, or the grip slipped), before the arm strains against it.

**Force limit.**  Given a :class:`lfo_bt.skills.force.ForceLimit` (the task's force, or
``--force``, + 40 %), the drive also watches the hand's force along the part's motion — the
net force of the hand's contacts on the part's body (``HandContact.net_force_by_body``)
projected on the rail, or on the arc's tangent at the measured hand, in the sense of the
motion — and stops with a failure naming the force when its 0.25 s running mean exceeds the
limit (a latched door, a stuck drawer).  It reads contact forces and the environment's joint
geometry, not the joint's reading.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.backend import WorldState
from lfo_bt.errors import PlanningError, TaskFailure
from lfo_bt.model.environment import Articulation
from lfo_bt.motion.primitives import arc_poses, line_poses
from lfo_bt.motion.retarget import MIN_SHARE, PANEL_CLEARANCE_M, Retargeted, step_away_goal, swept_panel_clearance
from lfo_bt.skills.force import ForceLimit, ForceRecord, hand_force_along, record_force
from lfo_bt.skills.grasping import HAND_TURN, grasp_point, handle_point
from lfo_bt.tasks import Check

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = [
    "ArticulationAim",
    "closed_on_stop",
    "held_articulation",
    "articulation_feedback",
    "drive_handle",
    "turn_handle",
    "slide_handle",
    "force_limit",
    "record_limit",
]

Progress = Callable[[str], None]

DRIVE_SPEED = 0.6  #: share of the planner's limits while driving a handle
DRIVE_TOLERANCE_M = 0.004  #: [m] IK position tolerance along a handle's path
MIN_SWEEP_RAD = math.radians(0.5)  #: a door this close to its target is not moved
MIN_TRAVEL_M = 0.003  #: a drawer this close to its target is not moved [m]
#: The path runs past the target by this much, so the joint's reading, not the path's end,
#: stops the motion.
OVERSHOOT_RAD = math.radians(2.0)
#: a turn that ends this close to the closed stop closes the door onto it [rad] (RV-OR aims
#: 0.5° short of it; an RV-RV that leaves it open ends farther)
ONTO_STOP_RAD = math.radians(3.0)
OVERSHOOT_M = 0.01
ARC_STEP_M = 0.01  #: [m] spacing of an arc's samples
ARC_REFINE = 3  #: an arc whose joint path jumps between two samples is planned again this many times finer
LINE_STEP_M = 0.008  #: [m] spacing of a rail's samples
MIN_RAIL_ALIGNMENT = 0.5  #: cosine: a demonstrated direction further off the rail is refused
#: The waist's IK regularization while a handle is driven with the demonstrated posture (the
#: single-solve default; the path default 1e-2 let the posture turn the torso 0.45 rad into a
#: swinging door, issue 14)
POSTURE_WAIST_WEIGHT = 5e-2
#: The base's IK weight while a door swings: light, so the robot steps back and turns with it
#: (robots/g1/NOTES.md: 1e-2 opened the door to 110° with a 0.25 m step at 90°).
DOOR_BASE_WEIGHT = 1e-2


@dataclass(frozen=True)
class ArticulationAim:
    """What an articulation behaviour aimed at, for its postcondition: the joint's value when
    the task started and the value it drove toward [rad or m]."""

    name: str
    start: float
    target: float
    detach: float = 0.0  #: the detach angle or distance the task aimed at [rad or m]

    def share_reached(self, value: float) -> float:
        """How much of the aimed-at motion (``start`` → ``target``) the joint made (1 = all)."""
        want = self.target - self.start
        return 1.0 if abs(want) < 1e-9 else (value - self.start) / want

_PART = {"revolute": "a hinged part", "prismatic": "a sliding part"}


_KIND_NAME = {"revolute": "door", "prismatic": "drawer"}


def closed_on_stop(world: WorldState, ctx: DecoderContext, kind: str, tolerance: float, fmt: Callable[[float], str]) -> Check:
    """A closing task's postcondition: the held articulation is of ``kind`` and rests within
    ``tolerance`` [rad or m] of its closed stop; ``fmt`` renders its value for the reason."""
    name = ctx.held_object(ctx.active_hand)
    if name not in world.articulations:
        return Check(False, f"no {_KIND_NAME[kind]} held")
    a = world.articulations[name]
    if a.kind != kind:
        return Check(False, f"{name} is not a {_KIND_NAME[kind]} ({a.kind})")
    return Check(a.value - a.range[0] <= tolerance, f"{name} at {fmt(a.value)}")


def held_articulation(ctx: DecoderContext, kind: str, task_type: str) -> tuple[str, str, Articulation]:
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


def articulation_feedback(ctx: DecoderContext, name: str, target: float | None = None) -> str:
    a = ctx.world().articulations[name]
    if a.kind == "revolute":
        now = f"{math.degrees(a.value):.0f}°"
        return f"{name} {now}" + (f"/{math.degrees(target):.0f}°" if target is not None else "")
    now = f"{a.value * 100:.0f}"
    return f"{name} {now}" + (f"/{target * 100:.0f} cm" if target is not None else " cm")


FOLLOW_SLIP_M = 0.04  #: [m] the hand may drift this far from the handle before the part "does not follow"


def _follows(ctx: DecoderContext, side: str, name: str, point):
    """A guard: the handle moves with the hand.  The measured tool point is compared with
    where the handle is now (from the joint's measured value); if they part by more than
    :data:`FOLLOW_SLIP_M` beyond their offset at the start, the door or drawer is locked or
    blocked, or the grip slipped — stop before the arm strains against it."""
    offset0 = ctx.measured_tool_pose(side, point)[:3, 3] - handle_point(ctx, name)

    def check(w) -> str | None:
        d = ctx.measured_tool_pose(side, point)[:3, 3] - handle_point(ctx, name) - offset0
        slip = float(np.linalg.norm(d))
        return None if slip < FOLLOW_SLIP_M else f"the {name} does not follow the hand ({slip * 100:.1f} cm off its handle): locked or blocked?"

    return check



LIMIT_MEANING = "the hand's force along the {part}'s motion (contact forces on it), limited to the force + 40 %"


def force_limit(ctx: DecoderContext, task, name: str) -> ForceLimit:
    """The limit on the hand's force for ``task`` (its skill's force, or ``--force``) driving ``name``."""
    return ForceLimit(name, ctx.force(task.skill))


def record_limit(ctx: DecoderContext, task, limit: ForceLimit, kind: str) -> None:
    """Put a limited task's force in the report: the model's, the one used, the peak measured."""
    record_force(ctx, task, ForceRecord(LIMIT_MEANING.format(part=_KIND_NAME[kind]), float(task.skill.force), limit.model_N,
                                        limit.measured_N, limit.limit_N, limit.peak_N <= limit.limit_N))


def _motion_sense(ctx: DecoderContext, side: str, name: str, point, rising: bool) -> Callable[[WorldState], np.ndarray]:
    """Unit direction the handle moves in for the drive's sense [world]: the rail, or the arc's
    tangent at the measured tool point (from the environment's hinge, not the joint's reading)."""
    art = ctx.environment.articulation(name)
    ja = np.asarray(art.axis, float)
    sign = 1.0 if rising else -1.0
    if art.kind == "prismatic":
        return lambda w: sign * ja
    o = np.asarray(art.anchor, float)

    def tangent(w) -> np.ndarray:
        t = np.cross(ja, ctx.measured_tool_pose(side, point)[:3, 3] - o)
        n = float(np.linalg.norm(t))
        return sign * t / n if n > 1e-6 else np.zeros(3)

    return tangent


#: the demonstrated posture's weight along a handle's path, tried in turn until a path runs to
#: its end (then the longest): a full-weight posture can lead the arm into a shape from which
#: the rest of the arc is not continuous (the example fridge: a 0.8 rad shoulder flip at 23 of
#: 39 samples), where a lighter one still shapes the elbow
POSTURE_PATH_SCALES = (1.0, 0.3, 0.0)


def _reachable_with_posture(ctx: DecoderContext, side: str, poses: Sequence[np.ndarray], point: Sequence[float], postures: list,
                            what: str, usable: Callable[[np.ndarray], int] | None = None, **kw) -> tuple[np.ndarray, tuple[int, str] | None]:
    """:meth:`DecoderContext.plan_reachable` with the demonstrated posture at the weights of
    :data:`POSTURE_PATH_SCALES` in turn: the first path that runs to its end (and all of whose
    rows ``usable(Q)`` accepts), else the one that goes furthest.  When that is not the
    full-weight one, ``notes["posture_dropped"]`` says so and why (the posture is a preference,
    the handle's path is the task)."""
    best: tuple[int, np.ndarray, tuple[int, str] | None, float] | None = None
    first_why = ""
    for scale in POSTURE_PATH_SCALES if postures else (1.0,):
        tried = [[dataclasses.replace(p, weight=p.weight * scale) for p in ps] for ps in postures] if scale > 0 else []
        Q, stop = ctx.plan_reachable(side, poses, point, tried, what, posture_waist_weight=POSTURE_WAIST_WEIGHT, **kw)
        n = min(len(Q), usable(Q)) if usable is not None else len(Q)
        if best is None or n > best[0]:
            best = (n, Q, stop, scale)
        if stop is None and n == len(Q):
            break
        first_why = first_why or (stop[1] if stop is not None else f"only {n - 1} of {len(poses)} samples usable")
    assert best is not None
    if postures and best[3] < 1.0:
        ctx.notes.setdefault("posture_dropped", []).append({"what": what, "weight_kept": best[3], "why": first_why[:200]})
    return best[1], best[2]


def drive_handle(ctx: DecoderContext, side: str, name: str, point: Sequence[float], poses: Sequence[np.ndarray], target: float, what: str,
                 progress: Progress, speed: float, Q: np.ndarray | None = None, limit: ForceLimit | None = None,
                 posture_task: object | None = None) -> None:
    """Stream the hand along ``poses`` (or the joint path ``Q`` already planned for them) until
    the joint of ``name`` reads ``target``; stop early (a failure) if the part does not follow
    the hand, or if the hand's force along the motion exceeds ``limit``.  ``posture_task``:
    the task whose demonstrated posture the arm follows along the path (issue 14)."""
    value = ctx.world().articulations[name].value
    reached = (lambda v: v >= target) if target > value else (lambda v: v <= target)
    follows = _follows(ctx, side, name, point)
    sense = _motion_sense(ctx, side, name, point, target > value)
    body = [ctx.body_of(name)]
    hit: list[bool] = []

    def guard(w) -> str | None:
        progress(articulation_feedback(ctx, name, target))
        if reached(w.articulations[name].value):
            hit.append(True)
            return "reached"
        if limit is not None:
            why = limit.update(hand_force_along(w, side, sense(w), body), w.time)
            if why is not None:
                return why
        return follows(w)

    if Q is None:
        Q, stop = _reachable_with_posture(ctx, side, poses, point, ctx.posture_path(posture_task, side, len(poses)), what=what,
                                          tolerance=DRIVE_TOLERANCE_M)
        if stop is not None:
            raise PlanningError(f"{what}: no motion: {stop[1]}")
    try:
        ctx.execute(Q, what, guard=guard, speed=speed, settle=0.1)
    except TaskFailure:
        if not hit:  # stopped because the target was reached: that is success
            raise
    progress(articulation_feedback(ctx, name, target))


def turn_handle(ctx: DecoderContext, side: str, name: str, center: Sequence[float], axis: Sequence[float], target: float, what: str,
                progress: Progress, speed: float = DRIVE_SPEED, task: str = "RV-RV", demonstrated: float | None = None,
                limit: ForceLimit | None = None, posture_task: object | None = None) -> float:
    """Carry the held handle about the hinge (``center``, ``axis`` in the joint's sense) until
    the joint reads ``target`` [rad]; the door's measured angle ends the motion.

    Retargeting: the arc is executed as far as the body reaches it (IK, base included) and as
    far as the swinging panel stays clear of the robot's trunk and idle arm; a shorter turn
    than asked is recorded in ``ctx.retargeted`` (``demonstrated`` [rad]: the sweep the person
    showed, default the asked one).  ``limit``: see :func:`drive_handle`.  ``posture_task``:
    the task whose demonstrated posture the arm follows along the arc, time-mapped (issue 14;
    the hand target stays the priority).  Returns the joint value driven toward [rad]."""
    start = ctx.world().articulations[name].value
    sweep = target - start
    if abs(sweep) < MIN_SWEEP_RAD:
        return target
    point = grasp_point(ctx, side, name)
    T0 = ctx.tool_pose(side, point)
    # the hand turns less than the door (it rotates about the bar), keeping the wrist in range
    total = sweep + math.copysign(OVERSHOOT_RAD, sweep)
    # the base steps along as the door swings (a person steps back and turns)
    idle = "left" if side == "right" else "right"
    kin = ctx.primitives.ik.kin
    # closing onto the stop: the base heads back to where it stood when the hand took the
    # closed door's handle (a reach known to work there), as a person steps back in; the
    # panel's clearance still comes first.  Pulled only to where it stood at each waypoint,
    # the waist ran to its limits 9 mm short and the door stayed 6–6.5° open (close-fridge,
    # kitchen variation seeds 6, 11, 12).  Only onto the stop: pulled home while the door
    # still swung through its middle, the panel came within reach of the trunk (seed 11)
    home = getattr(ctx, "grasp_bases", {}).get((side, name))
    lo = ctx.environment.articulation(name).range[0]
    closing = home is not None and abs(target - lo) < ONTO_STOP_RAD < abs(start - lo)

    def plan_arc(step: float) -> tuple[list, list, np.ndarray, tuple[int, str] | None]:
        poses = arc_poses(T0, center, axis, total, step=step, turn=HAND_TURN)[1:]
        edges = [T[:3, 3] for T in poses]  # the handle, near the free edge, stands for the panel's end

        def goals(i: int, base: np.ndarray) -> np.ndarray:
            g = step_away_goal(kin, idle, center, axis, edges[i])
            return home if closing and np.allclose(g, kin.base_q()) else g

        # issue 14, partial: on a mobile mount the arc is planned without the posture — with the
        # light base weight a swinging door needs, the torso-relative posture walked the base 14 cm
        # aside (example fridge, seed 5) and left the arm where no way off the handle was
        # continuous (the release moved the door 14 mm); a firmer base then lost the door's reach
        arc_posture = [] if ctx.primitives.ik.moves_base() else ctx.posture_path(posture_task, side, len(poses))
        # Q[0] is the start; Q[i] reaches poses[i-1]
        clear = lambda Q: 1 + swept_panel_clearance(kin, Q[1:], ctx.path_joints(Q), idle, center, axis, edges)  # noqa: E731
        Q, stop = _reachable_with_posture(ctx, side, poses, point, arc_posture, what=what, usable=clear,
                                          orientation="bar", tolerance=DRIVE_TOLERANCE_M, base_weight=DOOR_BASE_WEIGHT, base_goals=goals)
        return poses, edges, Q, stop

    poses, edges, Q, stop = plan_arc(ARC_STEP_M)
    if stop is not None and "jumps" in stop[1]:
        # "path too coarse or branch flip": the same arc in finer samples tells them apart — a
        # fast but continuous turn of the arm passes, a flip still jumps.  Kept if it goes
        # farther (the fridge, kitchen variation seed 9: the elbow turned 0.39 rad in one 1 cm
        # sample at 30°, and the door stopped there)
        fine = plan_arc(ARC_STEP_M / ARC_REFINE)
        if (len(fine[2]) - 1) / len(fine[0]) > (len(Q) - 1) / len(poses):
            ctx.notes.setdefault("arc_refined", []).append({"what": what, "why": stop[1][:160], "kept_share": round((len(fine[2]) - 1) / len(fine[0]), 3)})
            poses, edges, Q, stop = fine
    why = f"out of reach: {stop[1]}" if stop is not None else ""
    safe = swept_panel_clearance(kin, Q[1:], ctx.path_joints(Q), idle, center, axis, edges)
    if safe < len(Q) - 1:
        why = f"the door would come within {PANEL_CLEARANCE_M * 100:.0f} cm of the robot's body or {idle} arm"
        Q = Q[: safe + 1]
    n = len(Q) - 1  # arc samples kept
    if n < len(poses):
        reach = total * n / len(poses)  # the arc's angle at the last kept sample
        new_target = start + (reach - math.copysign(OVERSHOOT_RAD, sweep) if abs(reach) > OVERSHOOT_RAD else 0.0)
        asked = abs(demonstrated) if demonstrated is not None else abs(sweep)
        if n == 0 or abs(new_target - start) < MIN_SHARE * asked:
            raise TaskFailure(f"{what}: no motion: {why}")
        ctx.retargeted.append(Retargeted(task, math.degrees(asked), math.degrees(abs(new_target - start)), "deg", why).as_dict())
        target = new_target
        poses = poses[:n]
    drive_handle(ctx, side, name, point, poses, target, what, progress, speed, Q=Q, limit=limit)
    return target


def slide_handle(ctx: DecoderContext, side: str, name: str, direction: Sequence[float], target: float, what: str,
                 progress: Progress, speed: float = DRIVE_SPEED, limit: ForceLimit | None = None,
                 posture_task: object | None = None) -> None:
    """Carry the held handle along the rail until the joint reads ``target`` [m];
    ``direction`` (the demonstrated one, world) must run along the rail.  ``limit`` and
    ``posture_task``: see :func:`drive_handle`."""
    art = ctx.environment.articulation(name)
    travel = target - ctx.world().articulations[name].value
    if abs(travel) < MIN_TRAVEL_M:
        return
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    ja = np.asarray(art.axis, float)
    along = float(d @ ja)
    if abs(along) < MIN_RAIL_ALIGNMENT:
        raise TaskFailure(f"{what}: the demonstrated direction is {math.degrees(math.acos(min(1, abs(along)))):.0f}° off the {name}'s rail")
    point = grasp_point(ctx, side, name)
    T0 = ctx.tool_pose(side, point)
    T1 = T0.copy()
    T1[:3, 3] += ja * (travel + math.copysign(OVERSHOOT_M, travel))
    drive_handle(ctx, side, name, point, line_poses(T0, T1, LINE_STEP_M)[1:], target, what, progress, speed, limit=limit,
                 posture_task=posture_task)


