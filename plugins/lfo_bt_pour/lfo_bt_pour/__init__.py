"""pour: rotate the held object about an axis and back (an example out-of-tree task plugin).

The object stays free in the air (NC → NC); what makes it *pour* is the rotation of the
hand about ``axis`` by ``angle``, held for ``hold`` seconds, then undone.  A demonstrator
says "pour" or "tilt"; the task sits between a pick and a place:
``grasp, PC-NC, pour, NC-PC, release``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import Field

from lfo_bt.model.skills import SkillParameters, UnitVec3
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import Check, TaskPlugin, TaskSpec

__all__ = ["PourSkill", "PourTask", "plugin"]


class PourSkill(SkillParameters):
    """Skill parameters of ``pour`` (world frame)."""

    axis: UnitVec3 = Field(description="rotation axis of the hand, through the grasp point")
    angle: Annotated[float, Field(gt=0, le=math.pi, allow_inf_nan=False)] = Field(description="tilt [rad]")
    hold: Annotated[float, Field(ge=0, le=30, allow_inf_nan=False)] = Field(default=1.0, description="time tilted [s]")


class PourTask(TaskPlugin):
    spec = TaskSpec(
        type="pour",
        start=ContactState.NC,
        end=ContactState.NC,
        skill_model=PourSkill,
        verbs={"pour": (("PC-NC", "pour", "NC-PC"),), "tilt": (("PC-NC", "pour", "NC-PC"),)},
        control="position",
        summary="rotate the held object about an axis and back",
    )

    def behaviour(self, task: Any, context: Any) -> Any:
        from lfo_bt_pour.behaviour import PourBehaviour

        return PourBehaviour(task, context)

    def postcondition(self, task: Any, world: Any, context: Any) -> Check:
        # Poured and back: the object is still held and upright again.
        obj = context.held_object(context.active_hand)
        if obj is None:
            return Check(False, "no object in hand after pouring")
        tilt = context.tilt_deg(obj, world)
        return Check(tilt < 20.0, f"{obj} tilted {tilt:.0f}° after pouring")

    def encode(self, segment: Any, context: Any) -> Any:
        raise NotImplementedError("pour: this example plugin has no encoder daemon; write its task models by hand")

    def fit(self, segment: Any, context: Any) -> float:
        raise NotImplementedError("pour: this example plugin has no encoder daemon")


plugin = PourTask()
