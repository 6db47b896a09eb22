"""Driving articulations: carrying a held handle along a door's arc or a drawer's rail until
the joint reads its target.

The joint's *measured* value ends the motion, and a guard stops the pull when the part does
not follow the hand (locked, blocked, or the grip slipped), before the arm strains against it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.backend import WorldState
from lfo_bt.errors import TaskFailure
from lfo_bt.model.environment import Articulation
from lfo_bt.motion.primitives import arc_poses, line_poses
from lfo_bt.skills.grasping import HAND_TURN, grasp_point, handle_point

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = [
    "ArticulationAim",
    "held_articulation",
    "articulation_feedback",
    "drive_handle",
    "turn_handle",
    "slide_handle",
]

Progress = Callable[[str], None]

DRIVE_SPEED = 0.6  #: share of the planner's limits while driving a handle
DRIVE_TOLERANCE_M = 0.004  #: [m] IK position tolerance along a handle's path
MIN_SWEEP_RAD = math.radians(0.5)  #: a door this close to its target is not moved
MIN_TRAVEL_M = 0.003  #: a drawer this close to its target is not moved [m]
#: The path runs past the target by this much, so the joint's reading, not the path's end,
#: stops the motion.
OVERSHOOT_RAD = math.radians(2.0)
OVERSHOOT_M = 0.01
ARC_STEP_M = 0.01  #: [m] spacing of an arc's samples
LINE_STEP_M = 0.008  #: [m] spacing of a rail's samples
MIN_RAIL_ALIGNMENT = 0.5  #: cosine: a demonstrated direction further off the rail is refused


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



def drive_handle(ctx: DecoderContext, side: str, name: str, point: Sequence[float], poses: Sequence[np.ndarray], target: float, what: str,
                 progress: Progress, speed: float)  -> None:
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

    Q = ctx.plan(side, poses, point, what=what, tolerance=DRIVE_TOLERANCE_M)
    try:
        ctx.execute(Q, what, guard=guard, speed=speed, settle=0.1)
    except TaskFailure:
        if not hit:  # stopped because the target was reached: that is success
            raise
    progress(articulation_feedback(ctx, name, target))


def turn_handle(ctx: DecoderContext, side: str, name: str, center: Sequence[float], axis: Sequence[float], target: float, what: str,
                progress: Progress, speed: float = DRIVE_SPEED) -> None:
    """Carry the held handle about the hinge (``center``, ``axis`` in the joint's sense) until
    the joint reads ``target`` [rad]; the door's measured angle ends the motion."""
    sweep = target - ctx.world().articulations[name].value
    if abs(sweep) < MIN_SWEEP_RAD:
        return
    point = grasp_point(ctx, side, name)
    T0 = ctx.tool_pose(side, point)
    # the hand turns less than the door (it rotates about the bar), keeping the wrist in range
    poses = arc_poses(T0, center, axis, sweep + math.copysign(OVERSHOOT_RAD, sweep), step=ARC_STEP_M, turn=HAND_TURN)[1:]
    drive_handle(ctx, side, name, point, poses, target, what, progress, speed)


def slide_handle(ctx: DecoderContext, side: str, name: str, direction: Sequence[float], target: float, what: str,
                 progress: Progress, speed: float = DRIVE_SPEED) -> None:
    """Carry the held handle along the rail until the joint reads ``target`` [m];
    ``direction`` (the demonstrated one, world) must run along the rail."""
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
    drive_handle(ctx, side, name, point, line_poses(T0, T1, LINE_STEP_M)[1:], target, what, progress, speed)


