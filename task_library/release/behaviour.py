"""release: open the hand, retreat, and check the object rests in the release location."""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.skills import (
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    TaskFailure,
    WorldState,
    open_and_retreat,
)

UPRIGHT_DEG = 15.0  #: a free object counts as upright below this tilt
AT_REST = 0.05  #: [m/s]


class ReleaseBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side = ctx.active_hand
        obj = ctx.held_object(side)
        if obj is None:
            raise TaskFailure(f"nothing to release: the {side} hand holds nothing")
        open_and_retreat(ctx, side, obj, progress=self.progress)
        self.progress("letting it settle")
        ctx.robot.wait(0.3)


def behaviour(task: Task, context: DecoderContext) -> ReleaseBehaviour:
    return ReleaseBehaviour(task, context, name="release")


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """The hand is off the object; a free object rests upright inside the release area."""
    loc = task.skill.location
    obj = context.last_released
    if obj is None:
        return Check(False, "no release happened")
    body = context.body_of(obj)
    if any(body in h.bodies for h in world.hands.values()):
        return Check(False, f"a hand still touches {obj}")
    if context.is_articulation(obj):
        return Check(True, f"let go of {obj}")
    pose = world.objects[obj]
    p = pose.position
    if not context.environment.area(loc).contains(p):
        return Check(False, f"{obj} is not in {loc}: at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m")
    tilt = math.degrees(pose.tilt)
    if tilt > UPRIGHT_DEG:
        return Check(False, f"{obj} tilted {tilt:.0f}°")
    if float(np.linalg.norm(pose.linear_velocity)) > AT_REST:
        return Check(False, f"{obj} still moving")
    return Check(True, f"{obj} rests in {loc}, tilt {tilt:.0f}°")
