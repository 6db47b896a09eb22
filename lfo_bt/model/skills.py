"""Skill parameters of every task type (paper Tables I and II).

Only what a *daemon* fills from the demonstration is stored.  What the robot computes on
site — the grasp position and the release position (Table II) — is deliberately absent:
the object will not be where it was during the demonstration.

Conventions (SI units throughout):

* points and vectors are 3-tuples in the skill's ``frame`` (``world`` unless said);
* every ``axis`` is the unit direction of the **force the hand applies on the object**
  during the task — up for a pick (PC-NC), down for a place (NC-PC), the pull direction
  for opening a drawer (OP-PR), into the surface for wiping (PC-PC);
* ``force`` is the default magnitude on that axis [N], which ``lfo-bt run --force``
  can override;
* directions are validated: finite and normalized (|v| = 1 ± 1e-3);
* numbers are strict JSON numbers within physical bounds (:mod:`lfo_bt.model.bounds`):
  forces up to what the G1's hand exerts, points within a room, lengths within reach,
  angles within a turn, paths of at most :data:`~lfo_bt.model.bounds.MAX_WAYPOINTS` points.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from lfo_bt.model.bounds import (
    MAX_ANGLE_RAD,
    MAX_HAND_FORCE_N,
    MAX_LENGTH_M,
    MAX_WAYPOINTS,
    Coordinate,
    Force,
    Length,
    Number,
)

__all__ = [
    "Frame",
    "Vec2",
    "Vec3",
    "UnitVec3",
    "SkillParameters",
    "GraspSkill",
    "ReleaseSkill",
    "WaypointsSkill",
    "DetachingAxisSkill",
    "AttachingAxisSkill",
    "PlaneSkill",
    "LineSkill",
    "ArcSkill",
    "GraspType",
    "DEFAULT_FORCE_N",
    "MAX_HAND_FORCE_N",
]

Finite = Number
#: An in-plane stroke coordinate (u, v) [m].
Vec2 = tuple[Length, Length]
#: A point [m]: each coordinate a strict number within a room (``MAX_COORDINATE_M``).
Vec3 = tuple[Coordinate, Coordinate, Coordinate]
#: A direction's components (before the unit check).
_Dir3 = tuple[Number, Number, Number]
Frame = Literal["world", "object", "environment-area"]

#: Default force magnitude a daemon writes when the demonstration cannot tell [N].
DEFAULT_FORCE_N = 5.0
_UNIT_TOL = 1e-3


def _unit(v: tuple[float, float, float]) -> tuple[float, float, float]:
    n = math.sqrt(sum(x * x for x in v))
    if abs(n - 1.0) > _UNIT_TOL:
        raise ValueError(f"not a unit vector (norm {n:.4g})")
    return v


UnitVec3 = Annotated[_Dir3, AfterValidator(_unit)]


class SkillParameters(BaseModel):
    """Base of all skill models: strict (unknown fields are an error, not ignored)."""

    model_config = ConfigDict(extra="forbid")

    frame: Frame = Field(default="world", description="frame of every point and vector below", json_schema_extra={"summary": False})


# --- Table II: grasp and release -----------------------------------------------------------

#: Grasp types, collapsed as Microsoft's encoder collapses its 12 taxonomy names.
GraspType = Literal["power", "precision", "hook"]


class GraspSkill(SkillParameters):
    """Table II, grasp: filled by the daemon. The grasp *position* is computed on site."""

    object: str = Field(min_length=1, description="target object name, as in the environment model")
    attributes: dict[str, str] = Field(default_factory=dict, description="spoken attributes, e.g. {'color': 'red'}", json_schema_extra={"summary": False})
    grasp_type: GraspType = "power"
    hand: Literal["right", "left"] = Field(description="manipulating hand (the demonstrator's own)")
    location: str = Field(min_length=1, description="grasp location: a semantic area of the environment model")


class ReleaseSkill(SkillParameters):
    """Table II, release: the release *position* inside the area is computed on site."""

    location: str = Field(min_length=1, description="release location: a semantic area of the environment model")


# --- Table I: position goal ------------------------------------------------------------------


class WaypointsSkill(SkillParameters):
    """NC-NC: the hand's path as spatially discretized waypoints [m]."""

    waypoints: list[Vec3] = Field(min_length=2, max_length=MAX_WAYPOINTS, description="hand positions along the path [m]",
                                  json_schema_extra={"unit": "m"})


# --- Table I: force goal ---------------------------------------------------------------------


class _AxisForceSkill(SkillParameters):
    axis: UnitVec3 = Field(description="unit direction of the force the hand applies on the object", json_schema_extra={"unit": "unit"})
    force: Force = DEFAULT_FORCE_N


class DetachingAxisSkill(_AxisForceSkill):
    """NC-PC, OP-PR, OR-RV (Table I: detaching axis direction; force on the axis)."""


class AttachingAxisSkill(_AxisForceSkill):
    """PC-NC, PR-OP, RV-OR (Table I: attaching axis direction; force on the axis)."""


# --- Table I: hybrid ------------------------------------------------------------------------


class PlaneSkill(SkillParameters):
    """PC-PC: a trajectory in the maintained 2-D plane, pressed along the surface normal."""

    origin: Vec3 = Field(description="plane origin, where the stroke starts [m]", json_schema_extra={"unit": "m"})
    plane_axes: tuple[UnitVec3, UnitVec3] = Field(description="orthonormal in-plane axes (u, v)", json_schema_extra={"unit": "unit", "summary": False})
    trajectory: list[Vec2] = Field(min_length=2, max_length=MAX_WAYPOINTS, description="hand path in plane coordinates (u, v) [m]",
                                   json_schema_extra={"unit": "m"})
    axis: UnitVec3 = Field(description="force direction: into the surface (−normal)", json_schema_extra={"unit": "unit"})
    force: Force = DEFAULT_FORCE_N

    @model_validator(mode="after")
    def _orthonormal(self) -> PlaneSkill:
        u, v = self.plane_axes
        if abs(sum(a * b for a, b in zip(u, v))) > 1e-2:
            raise ValueError("plane_axes: u and v are not orthogonal")
        return self


class LineSkill(SkillParameters):
    """PR-PR: a 1-D distance along a line; force allowed only in the plane orthogonal to it."""

    origin: Vec3 = Field(description="hand position at the start [m]", json_schema_extra={"unit": "m", "summary": False})
    axis: UnitVec3 = Field(description="line direction (normal of the force plane)", json_schema_extra={"unit": "unit"})
    distance: Annotated[Length, Field(ge=0.0)] = Field(description=f"travel along axis [m], at most {MAX_LENGTH_M:g} m",
                                                       json_schema_extra={"unit": "m"})
    force: Force = DEFAULT_FORCE_N


class ArcSkill(SkillParameters):
    """RV-RV: an arc (angle, radius) about a hinge; force toward the rotation centre."""

    center: Vec3 = Field(description="a point on the hinge axis, level with the hand [m]", json_schema_extra={"unit": "m"})
    hinge_axis: UnitVec3 = Field(description="rotation axis; the angle is signed by the right-hand rule", json_schema_extra={"unit": "unit"})
    radius: Annotated[Length, Field(gt=0.0)] = Field(description=f"hand distance from the axis [m], at most {MAX_LENGTH_M:g} m",
                                                     json_schema_extra={"unit": "m"})
    angle: Annotated[Number, Field(ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD)] = Field(
        description="rotation of the hand about hinge_axis [rad], at most one turn", json_schema_extra={"unit": "rad"})
    axis: UnitVec3 = Field(description="direction from the hand to the rotation centre at the start", json_schema_extra={"unit": "unit", "summary": False})
    force: Force = DEFAULT_FORCE_N
