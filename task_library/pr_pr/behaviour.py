"""PR-PR (slide a drawer): the demonstrated distance along the rail."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import articulation_aim, held_articulation, share_reached, slide_handle
from lfo_bt.tasks import Check

REACHED = 0.9  #: share of the demonstrated distance that must be covered
STOP_MARGIN = 0.005  #: [m]


class LineBehaviour(TaskBehaviour):
    """Position control along the line; the orthogonal constraint force of the model is
    taken by the rail (not regulated)."""

    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, name, art = held_articulation(ctx, "prismatic", "PR-PR")
        value = ctx.world().articulations[name].value
        sign = 1.0 if float(np.asarray(s.axis) @ np.asarray(art.axis)) >= 0 else -1.0
        lo, hi = art.range
        target = float(np.clip(value + sign * s.distance, lo + STOP_MARGIN, hi - STOP_MARGIN))
        ctx.task_state[id(self.task)] = {"start": value, "target": target}
        slide_handle(ctx, side, name, s.axis, target, f"slide {name}", self.progress)


def behaviour(task: Any, context: Any) -> LineBehaviour:
    return LineBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """Still PR, and the drawer moved at least 90 % of the demonstrated distance."""
    aim = articulation_aim(task, world, context)
    if aim is None:
        return Check(False, "the drawer did not slide")
    name, value, st = aim
    return Check(share_reached(st, value) >= REACHED, f"{name} at {value * 100:.1f} cm (target {st['target'] * 100:.1f} cm)")
