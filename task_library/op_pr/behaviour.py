"""OP-PR (start opening a drawer): pull it off its closed stop along the rail.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the pull off the closed stop:
the hand's force on the drawer along its motion (the rail, from the hand's contact forces)
is limited to the force + 40 % (its 0.25 s running mean); a drawer that needs more (latched,
stuck) stops the task with a failure naming the force, and ``report.tasks[i].force`` gives
the largest mean measured.
"""

from __future__ import annotations


import numpy as np

from lfo_bt.skills import (
    TRANSITION_TRAVEL_M,
    ArticulationAim,
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    WorldState,
    force_limit,
    held_articulation,
    record_limit,
    slide_handle,
)

DETACH_DISTANCE = TRANSITION_TRAVEL_M  #: [m] off the stop before PR-PR takes over (the encoder's cut)


DETACH_SPEED = 0.4  #: share of the planner's limits while pulling off the stop


class DetachPrismaticBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "prismatic", "OP-PR")
        value = ctx.world().articulations[name].value
        sign = 1.0 if float(np.asarray(self.task.skill.axis) @ np.asarray(art.axis)) >= 0 else -1.0
        target = float(np.clip(value + sign * DETACH_DISTANCE, *art.range))
        self.outcome = ArticulationAim(name, value, target, DETACH_DISTANCE)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            slide_handle(ctx, side, name, self.task.skill.axis, target, f"pull {name} off its stop", self.progress, speed=DETACH_SPEED, limit=limit,
                         posture_task=self.task)  # issue 14: the arm follows the demonstrated posture
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "prismatic")


def behaviour(task: Task, context: DecoderContext) -> DetachPrismaticBehaviour:
    return DetachPrismaticBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """PR: the drawer left its stop."""
    if not isinstance(outcome, ArticulationAim) or outcome.name not in world.articulations:
        return Check(False, "the drawer was not pulled")
    moved = abs(world.articulations[outcome.name].value - outcome.start)
    return Check(moved >= DETACH_DISTANCE / 2, f"{outcome.name} {moved * 100:.1f} cm off its stop")
