"""PC-NC (pick up): detach the held object from its surface along the attaching axis.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the *detaching* force: the
hand's pull on the object along the axis beyond the object's weight share — measured as the
net force of the hand's contacts on the object (``HandContact.net_force_by_body``) projected
on the axis, minus the weight (measured before the lift as what holds the object up: hand
plus surface) × its component against the axis.  The lift stops and fails when the pull's
0.25 s running mean exceeds the force + 40 % ("the cup needs more than 2.8 N ..."): an object
stuck to its surface is not torn off.
"""

from __future__ import annotations


import numpy as np

from lfo_bt.skills import (
    TRANSITION_TRAVEL_M,
    Check,
    DecoderContext,
    ForceLimit,
    ForceRecord,
    Task,
    TaskBehaviour,
    WorldState,
    grasp_point,
    hand_force_along,
    record_force,
    supported_weight_N,
)

#: How far the object is lifted off its surface before the next task takes over [m]
#: (the convention the encoder cuts this transition with).
DETACH_DISTANCE = TRANSITION_TRAVEL_M
MEANING = "the hand's pull on the object along the axis beyond its weight (contact forces), limited to the force + 40 %"


class DetachBehaviour(TaskBehaviour):
    """Straight along ``skill.axis`` by :data:`DETACH_DISTANCE`, gently, the arm keeping the
    shape it grasped with (no posture target in contact).  Position control under a force
    limit (see the module's docstring); the holding guard watches the grip."""

    def run(self) -> None:
        ctx, side = self.context, self.context.active_hand
        obj = ctx.held_object(side)
        body = ctx.body_of(obj)
        axis = np.asarray(self.task.skill.axis, float)
        point = grasp_point(ctx, side, obj)
        T = ctx.tool_pose(side, point)
        T[:3, 3] += axis * DETACH_DISTANCE
        weight_share = supported_weight_N(ctx.world(), side, obj, body) * max(0.0, float(axis[2]) / float(np.linalg.norm(axis)))
        limit = ForceLimit(obj, ctx.force(self.task.skill))

        def pull(w: WorldState) -> str | None:
            return limit.update(hand_force_along(w, side, axis, [body]) - weight_share, w.time)

        self.progress(f"lift {obj} off")
        try:
            # 5 mm: a lift needs no finer aim, and a grasp a little off (noisy perception) ends
            # near where the IK's 2 mm default fails
            ctx.move(side, [T], point, f"lift {obj} off", guard=pull, speed=0.5, orientation="upright", tolerance=0.005)
        finally:
            record_force(ctx, self.task, ForceRecord(MEANING, float(self.task.skill.force), limit.model_N, limit.measured_N,
                                                     limit.limit_N, limit.peak_N <= limit.limit_N))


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
