"""push: slide a free object along its surface with the open hand (an example out-of-tree
task plugin, non-prehensile).

The object never leaves its surface (PC → PC) and is never grasped: the operation is the
single task ``push``, with no grasp and no release (``TaskSpec(prehensile=False)``); the
tree guards it with a contact condition — the object stays supported and upright — rather
than the holding guard.  A demonstrator says "push", "slide" or "shove".  The skill is the
direction and the distance in the surface's plane; the behaviour approaches behind the
object with the palm, pushes through contact, stops on the object's *measured*
displacement and backs off the way the palm came (:mod:`lfo_bt_push.behaviour`).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field

from lfo_bt import hookimpl
from lfo_bt.skills import ContactState, SkillParameters, TaskPlugin, TaskSpec, UnitVec3

__all__ = ["PushSkill", "PushTask", "plugin", "MAX_SLOPE"]

#: A push direction may rise out of the surface's plane by at most this (z component of the unit vector).
MAX_SLOPE = 0.05


def _in_plane(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if abs(v[2]) > MAX_SLOPE:
        raise ValueError(f"a push slides along the surface: the direction's z must be within ±{MAX_SLOPE} (it is {v[2]:.3f})")
    return v


class PushSkill(SkillParameters):
    """Skill parameters of ``push`` (world frame).  ``object``, ``hand`` and ``location``
    are what a grasp would name: the operation has no grasp, so its one task says them."""

    object: str = Field(min_length=1, description="the pushed object, as in the environment model")
    hand: Literal["right", "left"] = Field(description="the pushing hand (the demonstrator's own)")
    location: str = Field(min_length=1, description="the area the object rests in before the push")
    direction: Annotated[UnitVec3, AfterValidator(_in_plane)] = Field(
        description="unit direction the object slides in, in the surface's plane", json_schema_extra={"unit": "unit"})
    distance: Annotated[float, Field(gt=0.0, le=0.4, allow_inf_nan=False)] = Field(
        description="how far the object slides [m]", json_schema_extra={"unit": "m"})
    contact: Literal["palm"] = Field(default="palm", description="what touches the object (the open palm)",
                                     json_schema_extra={"summary": False})


class PushTask(TaskPlugin):
    spec = TaskSpec(
        type="push",
        start=ContactState.PC,
        end=ContactState.PC,
        skill_model=PushSkill,
        verbs={"push": (("push",),), "slide": (("push",),), "shove": (("push",),)},
        control="position",
        summary="slide a free object along its surface with the open hand (no grasp)",
        prehensile=False,
        applies_to=("free",),
    )

    @hookimpl
    def lfo_bt_synthetic_demonstrations(self, register: Any) -> None:
        from lfo_bt_push.demonstrator import push_cup

        register("push-cup", push_cup)


plugin = PushTask()
