"""Encoder daemon of RV-RV (paper Sec. IV-C): a circle fit of the manipulation gives the hinge axis, centre and radius; the angle is this task's.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.model.skills import ArcSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, fit_circle, residual_score, unit, vec3

MIN_POINTS = 5  #: fewer points of manipulation fit no circle
RADIUS_RANGE_M = (0.08, 1.5)  #: a plausible hinge radius [m]
MIN_SWEEP_RAD = math.radians(15)  #: a smaller sweep is no evidence of a hinge
#: What an arc's extra parameters (centre, radius) must buy back over a line, on the residual scale.
ARC_COMPLEXITY = 0.5


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> ArcSkill:
    """Circle fit of the whole manipulation (it all lies on the hinge's circle), reported for
    this task's own frames: the centre level with the hand, the angle swept."""
    c = fit_circle(context.manipulation_path)
    n = c.normal
    p0, p1 = segment.p[0], segment.p[-1]
    center = c.center + float((p0 - c.center) @ n) * n
    a, b = p0 - center, p1 - center
    a -= (a @ n) * n
    b -= (b @ n) * n
    angle = math.atan2(float(np.cross(a, b) @ n), float(a @ b))
    return ArcSkill(center=vec3(center), hinge_axis=vec3(n), radius=float(c.radius), angle=angle,
                    axis=vec3(unit(center - p0 - ((center - p0) @ n) * n)))


def fit(segment: Segment, context: EncoderContext) -> float:
    """Radial RMS from the best circle on the residual scale, less a complexity cost; an
    implausible hinge (radius outside :data:`RADIUS_RANGE_M`, a sweep under
    :data:`MIN_SWEEP_RAD`) scores −1000."""
    p = context.manipulation_path
    if len(p) < MIN_POINTS:
        return -1e3
    c = fit_circle(p)
    if not (RADIUS_RANGE_M[0] <= c.radius <= RADIUS_RANGE_M[1]) or c.angle < MIN_SWEEP_RAD:
        return -1e3
    return residual_score(c.rms) - ARC_COMPLEXITY
