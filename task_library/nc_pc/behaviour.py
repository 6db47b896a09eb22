"""NC-PC (place): bring the held object along the axis until it rests on a surface."""

from __future__ import annotations

from typing import Any

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import move_until_contact
from lfo_bt.tasks import Check

MAX_DESCENT = 0.12  #: [m] no surface within this distance is a failure


class AttachBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, side = self.context, self.context.active_hand
        obj = ctx.held_object(side)
        self.progress(f"place {obj}")
        moved = move_until_contact(ctx, side, obj, self.task.skill.axis, MAX_DESCENT, f"place {obj}")
        self.progress(f"{obj} down {moved * 100:.1f} cm, on a surface")


def behaviour(task: Any, context: Any) -> AttachBehaviour:
    return AttachBehaviour(task, context)


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """PC: the object met a surface in the last descent and is nearly still."""
    side = context.active_hand
    obj = context.held_object(side)
    contacts = context.notes.get("contacts", [])
    if obj is None or not contacts or contacts[-1]["object"] != obj:
        return Check(False, "no contact with a surface")
    v = float(abs(world.objects[obj].linear_velocity[2]))
    return Check(v < 0.05, f"{obj} on a surface, vertical speed {v:.3f} m/s")
