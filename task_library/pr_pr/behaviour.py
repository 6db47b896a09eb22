"""PR-PR (slide a drawer): the demonstrated distance along the rail.

**The force** (``skill.force``, or ``lfo-bt run --force``) is, in the model, the force
orthogonal to the rail (taken by the rail, not limited); here it is also the budget along
the rail: the hand's force on the drawer along its motion (the rail, from the hand's contact
forces) is limited to the force + 40 % (its 0.25 s running mean); a drawer that needs more
(latched, stuck) stops the task with a failure naming the force, and
``report.tasks[i].force`` gives the largest mean measured.
"""

from __future__ import annotations


import numpy as np

from lfo_bt.skills import (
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

REACHED = 0.9  #: share of the demonstrated distance that must be covered
STOP_MARGIN_M = 0.005  #: stay this far from a rail stop [m]


class LineBehaviour(TaskBehaviour):
    """Position control along the line, the hand's force along it limited (module docstring);
    the orthogonal constraint force of the model is taken by the rail (not regulated)."""

    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, name, art = held_articulation(ctx, "prismatic", "PR-PR")
        value = ctx.world().articulations[name].value
        sign = 1.0 if float(np.asarray(s.axis) @ np.asarray(art.axis)) >= 0 else -1.0
        lo, hi = art.range
        target = float(np.clip(value + sign * s.distance, lo + STOP_MARGIN_M, hi - STOP_MARGIN_M))
        self.outcome = ArticulationAim(name, value, target)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            slide_handle(ctx, side, name, s.axis, target, f"slide {name}", self.progress, limit=limit,
                         posture_task=self.task)  # issue 14: the arm follows the demonstrated posture
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "prismatic")


def behaviour(task: Task, context: DecoderContext) -> LineBehaviour:
    return LineBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """Still PR, and the drawer moved at least 90 % of the demonstrated distance."""
    if not isinstance(outcome, ArticulationAim) or outcome.name not in world.articulations:
        return Check(False, "the drawer did not slide")
    value = world.articulations[outcome.name].value
    return Check(outcome.share_reached(value) >= REACHED, f"{outcome.name} at {value * 100:.1f} cm (target {outcome.target * 100:.1f} cm)")
