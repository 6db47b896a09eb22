"""PR-PR (slide a drawer): the demonstrated distance along the rail."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import held_articulation, slide_handle
from lfo_bt.errors import TaskFailure
from lfo_bt.tasks import Check

REACHED = 0.9  #: share of the demonstrated distance that must be covered
STOP_MARGIN = 0.005  #: [m]


class LineBehaviour(TaskBehaviour):
    """Position control along the line; the orthogonal constraint force of the model is
    taken by the rail (not regulated)."""

    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, name, art = held_articulation(ctx)
        if art.kind != "prismatic":
            raise TaskFailure(f"PR-PR needs a sliding part; {name} is {art.kind}")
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
    st = context.task_state.get(id(task))
    name = context.held_object(context.active_hand)
    if st is None or name not in world.articulations:
        return Check(False, "the drawer did not slide")
    want = st["target"] - st["start"]
    got = world.articulations[name].value - st["start"]
    ok = abs(want) < 1e-6 or got / want >= REACHED
    return Check(ok, f"{name} at {world.articulations[name].value * 100:.1f} cm (target {st['target'] * 100:.1f} cm)")
