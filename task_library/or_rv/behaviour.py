"""OR-RV (start opening a door): pull the handle off the closed stop, a few degrees about the hinge."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import articulation_aim, handle_point, held_articulation, turn_handle
from lfo_bt.tasks import TRANSITION_TRAVEL_M, Check

#: The handle travels TRANSITION_TRAVEL_M along its arc before RV-RV takes over (the
#: encoder's cut); at least this angle off the stop [rad].
MIN_DETACH_ANGLE = math.radians(2.0)


class DetachRevoluteBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side, name, art = held_articulation(ctx, "revolute", "OR-RV")
        o, a = np.asarray(art.anchor), np.asarray(art.axis)
        value = ctx.world().articulations[name].value
        arm = handle_point(ctx, name) - o
        tangent = np.cross(a, arm)  # handle velocity for +angle
        sign = 1.0 if float(tangent @ np.asarray(self.task.skill.axis)) >= 0 else -1.0
        radius = float(np.linalg.norm(arm - a * (arm @ a)))
        detach = max(MIN_DETACH_ANGLE, TRANSITION_TRAVEL_M / max(radius, 0.05))
        target = float(np.clip(value + sign * detach, *art.range))
        ctx.task_state[id(self.task)] = {"start": value, "target": target, "detach": detach}
        turn_handle(ctx, side, name, o, a, target, f"pull {name} off its stop", self.progress, speed=0.4)


def behaviour(task: Any, context: Any) -> DetachRevoluteBehaviour:
    return DetachRevoluteBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """RV: the door turned off its stop (at least half the detach angle)."""
    aim = articulation_aim(task, world, context)
    if aim is None:
        return Check(False, "the door was not pulled")
    name, value, st = aim
    moved = abs(value - st["start"])
    return Check(moved >= st["detach"] / 2, f"{name} {math.degrees(moved):.1f}° off its stop")
