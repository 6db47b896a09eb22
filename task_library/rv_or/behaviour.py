"""RV-OR (close a door): turn the handle back about the hinge onto the closed stop.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the push onto the closed stop:
the hand's force on the door along its motion (the arc's tangent at the hand, from the
hand's contact forces) is limited to the force + 40 % (its 0.25 s running mean); a door that
needs more (latched, stuck) stops the task with a failure naming the force, and
``report.tasks[i].force`` gives the largest mean measured.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.skills import (
    ArticulationAim,
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    WorldState,
    closed_on_stop,
    force_limit,
    held_articulation,
    record_limit,
    turn_handle,
)

CLOSED_RAD = math.radians(2.0)  #: within this of the stop counts as closed [rad]
AIM_PAST_STOP_RAD = math.radians(0.5)  #: the turn aims this far short of the stop [rad]
CLOSE_SPEED = 0.5  #: share of the planner's limits while closing


class AttachRevoluteBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "revolute", "RV-OR")
        target = art.range[0] + AIM_PAST_STOP_RAD
        self.outcome = ArticulationAim(name, ctx.world().articulations[name].value, target)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            turn_handle(ctx, side, name, np.asarray(art.anchor), np.asarray(art.axis), target, f"close {name}", self.progress, speed=CLOSE_SPEED, limit=limit)
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "revolute")


def behaviour(task: Task, context: DecoderContext) -> AttachRevoluteBehaviour:
    return AttachRevoluteBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """OR: the door rests on its closed stop (within :data:`CLOSED_RAD`)."""
    return closed_on_stop(world, context, "revolute", CLOSED_RAD, lambda v: f"{math.degrees(v):.1f}°")
