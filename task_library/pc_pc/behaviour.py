"""PC-PC (wipe): slide the held object over the surface on the demonstrated plane
trajectory while pressing along the axis with the modelled normal force."""

from __future__ import annotations

from typing import Any

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import wipe
from lfo_bt.tasks import Check

#: Share of the stroke that must be pressed within ±50 % of the modelled force.
IN_BAND = 0.8
COVERED = 0.8  #: share of the demonstrated path the object must pass within 2 cm of


class WipeBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side = ctx.active_hand
        stats = wipe(ctx, side, ctx.held_object(side), self.task.skill, ctx.force(self.task.skill), self.progress)
        ctx.task_state[id(self.task)] = stats
        ctx.notes["wipe"] = stats


def behaviour(task: Any, context: Any) -> WipeBehaviour:
    return WipeBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """Still PC, the path covered, and the normal force in band for most of the stroke."""
    st = context.task_state.get(id(task))
    if st is None:
        return Check(False, "no stroke was made")
    ok = st["force_in_band"] >= IN_BAND and st["coverage"] >= COVERED
    return Check(ok, f"force within ±50 % of {st['target_N']:.1f} N for {st['force_in_band']:.0%} of the stroke, path covered {st['coverage']:.0%}")
