"""The stance step of an operation on a walking robot: choose where to stand, walk there.

Runs before an operation's grasp on a mobile mount (the tree builder adds it).  It gathers
the tool points the operation needs from the world as it is now and from the task model —
the grasp (the object where it stands, or the handle where it is), every demonstrated
waypoint and stroke point, the release area — asks :func:`lfo_bt.motion.stance.choose_stance`
for the cheapest base pose from which all of them are reachable, and walks there with a
ruckig-timed base motion streamed as locomotion velocity commands.  The arm holds its pose
while walking.  ``notes["stances"]`` in the report says where it stood and why.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.bridge import LockStep
from lfo_bt.errors import TaskFailure
from lfo_bt.motion.stance import choose_stance, walk_plan
from lfo_bt.skills.grasping import grasp_point, handle_point

__all__ = ["StanceBehaviour", "operation_points"]

#: After the walk the base settles this long before the grasp starts [s].
SETTLE_S = 0.3
#: Walking is done at this share of the walking limits (a robot among furniture).
WALK_SPEED = 0.8


def operation_points(ctx: Any, op: Any) -> tuple[str, list[np.ndarray], tuple[float, float, float]]:
    """(hand, world points the tool must reach, the tool point) for operation ``op``, now."""
    grasp, *middle, release = op.tasks
    side, obj = grasp.skill.hand, grasp.skill.object
    pts = [handle_point(ctx, obj) if ctx.is_articulation(obj) else np.asarray(ctx.world().objects[obj].position, float)]
    for t in middle:
        sk = t.skill
        if getattr(sk, "frame", "world") != "world":
            continue
        pts += [np.asarray(p, float) for p in getattr(sk, "waypoints", [])]
        origin = getattr(sk, "origin", None)
        if origin is not None and getattr(sk, "plane_axes", None) is not None:  # a stroke in a plane
            u, v = (np.asarray(a, float) for a in sk.plane_axes)
            pts += [np.asarray(origin, float) + a * u + b * v for a, b in sk.trajectory]
    if not ctx.is_articulation(obj):
        area = ctx.environment.area(release.skill.location)
        if release.skill.location != grasp.skill.location:
            c = np.asarray(area.center, float)
            c[2] = area.center[2] - area.size[2] / 2 + 0.05  # a held object's centre above the surface
            pts.append(c)
    return side, pts, grasp_point(ctx, side, obj)


class StanceBehaviour(TaskBehaviour):
    """Choose a stance for one operation and walk there (a no-op on a fixed mount)."""

    def __init__(self, operation: Any, context: Any, index: int):
        super().__init__(operation, context, name="stance")
        self.index = index

    def initialise(self) -> None:
        """Start the script; not a task of the model, so no posture is watched."""
        self.feedback_message = ""
        self.outcome = None
        self._ls = LockStep(self.run, self.name)
        self.context.running = self._ls

    def run(self) -> None:
        ctx = self.context
        prims = ctx.primitives
        if prims.mount != "mobile":
            return
        ik = prims.ik
        ik.set_q(dict(zip(ik.kin.controlled_joints, ctx.commanded_q())))
        side, pts, tool = operation_points(ctx, self.task)
        self.progress(f"choosing a stance for {len(pts)} points")
        choice = choose_stance(ik.kin, side, pts, tool)
        b0 = ik.kin.base_q()
        note = {"operation": self.index, "from": b0.round(3).tolist(), "to": choice.base_q.round(3).tolist(),
                "source": choice.source, "candidates": choice.candidates_tried}
        ctx.notes.setdefault("stances", []).append(note)
        if not choice.feasible:
            raise TaskFailure(f"no stance reaches the whole operation (tried {choice.candidates_tried}; closest misses by "
                              f"{max(choice.residuals_m) * 100:.1f} cm)")
        step = math.hypot(*(choice.base_q - b0)[:2])
        if choice.source == "here":
            return
        traj = walk_plan(b0, choice.base_q, ik.kin.base_joints, WALK_SPEED)
        note["walk_s"] = round(traj.duration, 2)
        n = int(math.ceil(traj.duration / ctx.dt))
        for k in range(1, n + 1):
            q, dq = traj.sample(k * ctx.dt)
            prims.command_base(q, dq)
            self.progress(f"walking {step * 100:.0f} cm, {k * ctx.dt:.1f}/{traj.duration:.1f} s")
            ctx.robot.step()
        prims.stop_base()
        ctx.robot.wait(SETTLE_S)
        ik.sync_base()
