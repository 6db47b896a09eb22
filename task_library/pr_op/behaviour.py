"""PR-OP (close a drawer): push it along the rail onto its closed stop.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the push onto the closed stop:
the hand's force on the drawer along its motion (the rail, from the hand's contact forces)
is limited to the force + 40 % (its 0.25 s running mean); a drawer that needs more (latched,
stuck) stops the task with a failure naming the force, and ``report.tasks[i].force`` gives
the largest mean measured.
"""

from __future__ import annotations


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
    slide_handle,
)

CLOSED_M = 0.006  #: [m] within this of the stop counts as closed
AIM_PAST_STOP_M = 0.002  #: the slide aims this far short of the stop [m]
CLOSE_SPEED = 0.5  #: share of the planner's limits while closing


class AttachPrismaticBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "prismatic", "PR-OP")
        target = art.range[0] + AIM_PAST_STOP_M
        self.outcome = ArticulationAim(name, ctx.world().articulations[name].value, target)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            slide_handle(ctx, side, name, self.task.skill.axis, target, f"close {name}", self.progress, speed=CLOSE_SPEED, limit=limit)
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "prismatic")


def behaviour(task: Task, context: DecoderContext) -> AttachPrismaticBehaviour:
    return AttachPrismaticBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """OP: the drawer rests on its closed stop (within :data:`CLOSED_M`)."""
    return closed_on_stop(world, context, "prismatic", CLOSED_M, lambda v: f"{v * 100:.1f} cm")
