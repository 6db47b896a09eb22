"""OR-RV (start opening a door): pull the handle off the closed stop, a few degrees about the hinge.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the pull off the closed stop:
the hand's force on the door along its motion (the arc's tangent at the hand, from the
hand's contact forces) is limited to the force + 40 % (its 0.25 s running mean); a door that
needs more (latched, stuck) stops the task with a failure naming the force, and
``report.tasks[i].force`` gives the largest mean measured.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.skills import (
    TRANSITION_TRAVEL_M,
    ArticulationAim,
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    WorldState,
    handle_point,
    force_limit,
    held_articulation,
    record_limit,
    turn_handle,
)

#: The handle travels TRANSITION_TRAVEL_M along its arc before RV-RV takes over (the
#: encoder's cut); at least this angle off the stop [rad].
MIN_DETACH_RAD = math.radians(2.0)


MIN_RADIUS_M = 0.05  #: a handle nearer its hinge than this is treated as this far [m]
DETACH_SPEED = 0.4  #: share of the planner's limits while pulling off the stop


class DetachRevoluteBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "revolute", "OR-RV")
        o, a = np.asarray(art.anchor), np.asarray(art.axis)
        value = ctx.world().articulations[name].value
        arm = handle_point(ctx, name) - o
        tangent = np.cross(a, arm)  # handle velocity for +angle
        sign = 1.0 if float(tangent @ np.asarray(self.task.skill.axis)) >= 0 else -1.0
        radius = float(np.linalg.norm(arm - a * (arm @ a)))
        detach = max(MIN_DETACH_RAD, TRANSITION_TRAVEL_M / max(radius, MIN_RADIUS_M))
        target = float(np.clip(value + sign * detach, *art.range))
        self.outcome = ArticulationAim(name, value, target, detach)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            turn_handle(ctx, side, name, o, a, target, f"pull {name} off its stop", self.progress, speed=DETACH_SPEED, limit=limit,
                        posture_task=self.task)  # issue 14: the arm follows the demonstrated posture
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "revolute")


def behaviour(task: Task, context: DecoderContext) -> DetachRevoluteBehaviour:
    return DetachRevoluteBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """RV: the door turned off its stop (at least half the detach angle)."""
    if not isinstance(outcome, ArticulationAim) or outcome.name not in world.articulations:
        return Check(False, "the door was not pulled")
    moved = abs(world.articulations[outcome.name].value - outcome.start)
    return Check(moved >= outcome.detach / 2, f"{outcome.name} {math.degrees(moved):.1f}° off its stop")
