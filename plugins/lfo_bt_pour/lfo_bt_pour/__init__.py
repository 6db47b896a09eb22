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

from lfo_bt.model.bounds import Number
from lfo_bt.skills import Check, ContactState, SkillParameters, TaskPlugin, TaskSpec, UnitVec3

#: The pour counts when the object was tilted at least this share of the demonstrated angle ...
TILT_REACHED = 0.8
UPRIGHT_DEG = 20.0  #: ... and it is back below this tilt at the end [deg]

__all__ = ["PourSkill", "PourTask", "plugin"]


class PourSkill(SkillParameters):
    """Skill parameters of ``pour`` (world frame)."""

    axis: UnitVec3 = Field(description="rotation axis of the hand, through the grasp point", json_schema_extra={"unit": "unit"})
    # strict numbers (lfo_bt.model.bounds): "1.2" or true is refused, not read as a number
    angle: Annotated[Number, Field(gt=0, le=math.pi)] = Field(description="tilt [rad]", json_schema_extra={"unit": "rad"})
    hold: Annotated[Number, Field(ge=0, le=30)] = Field(default=1.0, description="time tilted [s]", json_schema_extra={"unit": "s"})


class PourTask(TaskPlugin):
    spec = TaskSpec(
        type="pour",
        start=ContactState.NC,
        end=ContactState.NC,
        skill_model=PourSkill,
        verbs={"pour": (("PC-NC", "pour", "NC-PC"),), "tilt": (("PC-NC", "pour", "NC-PC"),)},
        control="position",
        summary="rotate the held object about an axis and back",
        applies_to=("free",),
    )

    def behaviour(self, task: Any, context: Any) -> Any:
        from lfo_bt_pour.behaviour import PourBehaviour

        return PourBehaviour(task, context)

    def postcondition(self, task: Any, world: Any, context: Any, outcome: Any = None) -> Check:
        """Poured and back: the object really tilted to at least :data:`TILT_REACHED` of the
        demonstrated angle (measured while held tilted), and it is upright again, still held."""
        from lfo_bt_pour.behaviour import PourOutcome

        obj = context.held_object(context.active_hand)
        if obj is None:
            return Check(False, "no object in hand after pouring")
        if not isinstance(outcome, PourOutcome):
            return Check(False, "the pour did not run")
        if outcome.max_tilt_deg < TILT_REACHED * outcome.demonstrated_deg:
            return Check(False, f"{obj} tilted only {outcome.max_tilt_deg:.0f}° of {outcome.demonstrated_deg:.0f}°")
        tilt = context.tilt_deg(obj, world)
        return Check(tilt < UPRIGHT_DEG, f"{obj} tilted {outcome.max_tilt_deg:.0f}° while pouring, {tilt:.0f}° after")

    def encode(self, segment: Any, context: Any) -> Any:
        raise NotImplementedError("pour: this example plugin has no encoder daemon; write its task models by hand")

    def fit(self, segment: Any, context: Any) -> float:
        raise NotImplementedError("pour: this example plugin has no encoder daemon")


plugin = PourTask()
