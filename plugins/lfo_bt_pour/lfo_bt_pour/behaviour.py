"""The decoder behaviour of ``pour``: tilt the held object about the axis, hold, tilt back.

Written like any built-in task behaviour: a :class:`lfo_bt.decoder.TaskBehaviour` whose
``run()`` is a blocking script against the decoder context.  The tree steps it one control
period per tick, the holding guard watches the grip, and a failure is a ``TaskFailure``.
"""

from __future__ import annotations

from lfo_bt.decoder import TaskBehaviour
from lfo_bt.decoder.manipulation import grasp_point
from lfo_bt.errors import TaskFailure
from lfo_bt.motion.primitives import arc_poses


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
        tilt = arc_poses(T0, T0[:3, 3], s.axis, s.angle, step=0.01)[1:]
        self.progress(f"tilting {obj}")
        ctx.execute(ctx.plan(side, tilt, point, what="tilt", tolerance=0.005), "tilt", speed=0.5)
        self.progress(f"pouring for {s.hold:.1f} s")
        ctx.robot.wait(s.hold)
        back = arc_poses(ctx.tool_pose(side, point), T0[:3, 3], s.axis, -s.angle, step=0.01)[1:]
        self.progress("tilting back")
        ctx.execute(ctx.plan(side, back, point, what="tilt back", tolerance=0.005), "tilt back", speed=0.5)
