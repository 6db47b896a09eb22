"""NC-PC (place): bring the held object along the axis until it rests on a surface."""

from __future__ import annotations


from lfo_bt.skills import (
    Check,
    DecoderContext,
    SurfaceContact,
    Task,
    TaskBehaviour,
    WorldState,
    move_until_contact,
)

MAX_DESCENT_M = 0.12  #: [m] no surface within this distance is a failure
AT_REST_M_S = 0.05  #: [m/s] vertical speed below which the placed object is still


class AttachBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, side = self.context, self.context.active_hand
        obj = ctx.held_object(side)
        self.progress(f"place {obj}")
        self.outcome = move_until_contact(ctx, side, obj, self.task.skill.axis, MAX_DESCENT_M, f"place {obj}")
        self.progress(f"{obj} down {self.outcome.moved_m * 100:.1f} cm, on a surface")


def behaviour(task: Task, context: DecoderContext) -> AttachBehaviour:
    return AttachBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """PC: the object met a surface in the last descent and is nearly still."""
    side = context.active_hand
    obj = context.held_object(side)
    if obj is None or not isinstance(outcome, SurfaceContact) or outcome.object != obj:
        return Check(False, "no contact with a surface")
    v = float(abs(world.objects[obj].linear_velocity[2]))
    return Check(v < AT_REST_M_S, f"{obj} on a surface, vertical speed {v:.3f} m/s")
