"""OP-PR (start opening a drawer): pull it off its closed stop along the rail."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import articulation_aim, held_articulation, slide_handle
from lfo_bt.tasks import TRANSITION_TRAVEL_M, Check

DETACH_DISTANCE = TRANSITION_TRAVEL_M  #: [m] off the stop before PR-PR takes over (the encoder's cut)


class DetachPrismaticBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "prismatic", "OP-PR")
        value = ctx.world().articulations[name].value
        sign = 1.0 if float(np.asarray(self.task.skill.axis) @ np.asarray(art.axis)) >= 0 else -1.0
        target = float(np.clip(value + sign * DETACH_DISTANCE, *art.range))
        ctx.task_state[id(self.task)] = {"start": value, "target": target}
        slide_handle(ctx, side, name, self.task.skill.axis, target, f"pull {name} off its stop", self.progress, speed=0.4)


def behaviour(task: Any, context: Any) -> DetachPrismaticBehaviour:
    return DetachPrismaticBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """PR: the drawer left its stop."""
    aim = articulation_aim(task, world, context)
    if aim is None:
        return Check(False, "the drawer was not pulled")
    name, value, st = aim
    moved = abs(value - st["start"])
    return Check(moved >= DETACH_DISTANCE / 2, f"{name} {moved * 100:.1f} cm off its stop")
