"""Encoder daemon of NC-NC (paper Sec. IV-C): the hand path, spatially discretized into waypoints.
"""

from __future__ import annotations

from lfo_bt.model.skills import WaypointsSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, arc_resample, vec3

WAYPOINT_SPACING_M = 0.05  #: one waypoint every this much of the path [m]


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> WaypointsSkill:
    """The hand path every :data:`WAYPOINT_SPACING_M` of its length, both ends included."""
    return WaypointsSkill(waypoints=[vec3(w) for w in arc_resample(segment.p, WAYPOINT_SPACING_M)])


def fit(segment: Segment, context: EncoderContext) -> float:
    """A contact transition says nothing about the shape of the path: neutral (0 on the
    residual scale of :func:`lfo_bt.skills.encoding.residual_score`)."""
    return 0.0
