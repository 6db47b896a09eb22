"""PR-OP (close a drawer): push it along the rail onto its closed stop."""

from __future__ import annotations

from typing import Any

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import held_articulation, slide_handle
from lfo_bt.tasks import Check

CLOSED = 0.006  #: [m] within this of the stop counts as closed


class AttachPrismaticBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "prismatic", "PR-OP")
        target = art.range[0] + 0.002
        ctx.task_state[id(self.task)] = {"target": target}
        slide_handle(ctx, side, name, self.task.skill.axis, target, f"close {name}", self.progress, speed=0.5)


def behaviour(task: Any, context: Any) -> AttachPrismaticBehaviour:
    return AttachPrismaticBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """OP: the drawer rests on its closed stop."""
    name = context.held_object(context.active_hand)
    if name not in world.articulations:
        return Check(False, "no drawer held")
    a = world.articulations[name]
    return Check(a.value - a.range[0] <= CLOSED, f"{name} at {a.value * 100:.1f} cm")
