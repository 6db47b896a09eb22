"""PC-NC (pick up): detach the held object from its surface along the attaching axis."""

from __future__ import annotations


import numpy as np

from lfo_bt.skills import (
    TRANSITION_TRAVEL_M,
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    WorldState,
    grasp_point,
)

#: How far the object is lifted off its surface before the next task takes over [m]
#: (the convention the encoder cuts this transition with).
DETACH_DISTANCE = TRANSITION_TRAVEL_M


class DetachBehaviour(TaskBehaviour):
    """Straight along ``skill.axis`` by :data:`DETACH_DISTANCE`, gently, the arm keeping the
    shape it grasped with (no posture target in contact).  Position control: the modelled
    force is not regulated while detaching; the holding guard watches the grip."""

    def run(self) -> None:
        ctx, side = self.context, self.context.active_hand
        obj = ctx.held_object(side)
        point = grasp_point(ctx, side, obj)
        T = ctx.tool_pose(side, point)
        T[:3, 3] += np.asarray(self.task.skill.axis) * DETACH_DISTANCE
        self.progress(f"lift {obj} off")
        # 5 mm: a lift needs no finer aim, and a grasp a little off (noisy perception) ends
        # near where the IK's 2 mm default fails
        ctx.move(side, [T], point, f"lift {obj} off", speed=0.5, orientation="upright", tolerance=0.005)


def behaviour(task: Task, context: DecoderContext) -> DetachBehaviour:
    return DetachBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """NC: the held object rose along the axis by most of the detach distance."""
    obj = context.held_object(context.active_hand)
    start = context.grasp_positions.get(obj)
    if obj is None or start is None or obj not in world.objects:
        return Check(False, "no held object to lift")
    moved = float(np.dot(np.asarray(world.objects[obj].position) - start, task.skill.axis))
    return Check(moved > 0.6 * DETACH_DISTANCE, f"{obj} lifted {moved * 100:.1f} cm")
