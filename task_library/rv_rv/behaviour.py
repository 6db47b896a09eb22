"""RV-RV (turn a door): the demonstrated arc about the hinge, by its angle."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import articulation_aim, held_articulation, hinge_on_site, share_reached, turn_handle
from lfo_bt.tasks import Check

#: The door must reach this share of the demonstrated sweep.
REACHED = 0.9
STOP_MARGIN = math.radians(2.0)  #: stay this far from a joint stop [rad]


class ArcBehaviour(TaskBehaviour):
    """Position control along the arc; the grasp's compliance takes up what the hinge
    estimate is off.  The radial force of the model is not regulated."""

    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, name, art = held_articulation(ctx, "revolute", "RV-RV")
        center, axis, sign = hinge_on_site(ctx, art, s.center, s.hinge_axis)
        value = ctx.world().articulations[name].value
        lo, hi = art.range
        target = float(np.clip(value + sign * s.angle, lo + STOP_MARGIN, hi - STOP_MARGIN))
        ctx.task_state[id(self.task)] = {"start": value, "target": target}
        turn_handle(ctx, side, name, center, axis, target, f"turn {name}", self.progress)


def behaviour(task: Any, context: Any) -> ArcBehaviour:
    return ArcBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """Still RV, and the door swept at least 90 % of the demonstrated angle."""
    aim = articulation_aim(task, world, context)
    if aim is None:
        return Check(False, "the door did not turn")
    name, value, st = aim
    return Check(share_reached(st, value) >= REACHED, f"{name} at {math.degrees(value):.0f}° (target {math.degrees(st['target']):.0f}°)")
