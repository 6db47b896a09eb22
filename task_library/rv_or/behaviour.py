"""RV-OR (close a door): turn the handle back about the hinge onto the closed stop."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import held_articulation, turn_handle
from lfo_bt.tasks import Check

CLOSED = math.radians(2.0)  #: within this of the stop counts as closed [rad]


class AttachRevoluteBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "revolute", "RV-OR")
        target = art.range[0] + math.radians(0.5)
        ctx.task_state[id(self.task)] = {"target": target}
        turn_handle(ctx, side, name, np.asarray(art.anchor), np.asarray(art.axis), target, f"close {name}", self.progress, speed=0.5)


def behaviour(task: Any, context: Any) -> AttachRevoluteBehaviour:
    return AttachRevoluteBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """OR: the door rests on its closed stop."""
    name = context.held_object(context.active_hand)
    if name not in world.articulations:
        return Check(False, "no door held")
    a = world.articulations[name]
    return Check(a.value - a.range[0] <= CLOSED, f"{name} at {math.degrees(a.value):.1f}°")
