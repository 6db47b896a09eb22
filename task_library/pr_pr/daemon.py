"""Encoder daemon of PR-PR (paper Sec. IV-C): a line fit of the manipulation; the distance along it; force only in the orthogonal plane.
"""

from __future__ import annotations

from lfo_bt.model.skills import LineSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, fit_line, residual_score, vec3

MIN_POINTS = 3  #: fewer points of manipulation fit no line


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> LineSkill:
    """Line fit of the whole manipulation (it all lies on the rail); distance of this task along it."""
    d = fit_line(context.manipulation_path).direction
    dist = max(0.0, float((segment.p[-1] - segment.p[0]) @ d))
    return LineSkill(origin=vec3(segment.p[0]), axis=vec3(d), distance=dist)


def fit(segment: Segment, context: EncoderContext) -> float:
    """RMS distance of the manipulation from its best line, on the residual scale."""
    p = context.manipulation_path
    if len(p) < MIN_POINTS:
        return -1e3
    return residual_score(fit_line(p).rms)
