"""The decoder behaviour of ``pour``: tilt the held object about the axis, hold, tilt back.

Written like any built-in task behaviour: a :class:`lfo_bt.decoder.TaskBehaviour` whose
``run()`` is a blocking script against the decoder context.  The tree steps it one control
period per tick, the holding guard watches the grip, and a failure is a ``TaskFailure``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_bt.skills import TaskBehaviour, TaskFailure, arc_poses, grasp_point

TILT_SPEED = 0.5  #: share of the planner's limits while tilting
ARC_STEP_M = 0.01  #: [m] spacing of the tilt's tool-path samples
TILT_TOLERANCE_M = 0.005  #: [m] IK position tolerance of the tilt


@dataclass(frozen=True)
class PourOutcome:
    """What the pour measured: the object's largest tilt while it was held tilted [deg]."""

    max_tilt_deg: float
    demonstrated_deg: float




class PourBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side = ctx.active_hand
        obj = ctx.held_object(side)
        if obj is None:
            raise TaskFailure("pour: nothing in hand")
        point = grasp_point(ctx, side, obj)
        T0 = ctx.tool_pose(side, point)
        # rotate the tool frame about the axis through the grasp point: the object turns in place
        tilt = arc_poses(T0, T0[:3, 3], s.axis, s.angle, step=ARC_STEP_M)[1:]
        self.progress(f"tilting {obj}")
        ctx.execute(ctx.plan(side, tilt, point, what="tilt", tolerance=TILT_TOLERANCE_M), "tilt", speed=TILT_SPEED)
        self.progress(f"pouring for {s.hold:.1f} s")
        most = ctx.tilt_deg(obj)
        for _ in range(max(1, round(s.hold / ctx.dt))):  # hold, reading the tilt the object really has
            ctx.robot.step()
            most = max(most, ctx.tilt_deg(obj))
        self.outcome = PourOutcome(most, math.degrees(s.angle))
        back = arc_poses(ctx.tool_pose(side, point), T0[:3, 3], s.axis, -s.angle, step=ARC_STEP_M)[1:]
        self.progress("tilting back")
        ctx.execute(ctx.plan(side, back, point, what="tilt back", tolerance=TILT_TOLERANCE_M), "tilt back", speed=TILT_SPEED)
