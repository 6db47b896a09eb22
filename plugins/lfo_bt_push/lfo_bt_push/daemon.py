"""Encoder daemon of ``push``: the direction and distance the object slid, in the surface's plane.

The object track (the RGB-D side) says how far the object really went between the start of
contact (the detector's grasp pause) and its end (the release pause); without a track, the
hand's own travel over the segment stands in.  The fit is how straight and level the
hand's path is — a push slides along a line in the surface's plane — on the one scale every
daemon uses (:func:`lfo_bt.skills.encoding.residual_score`).
"""

from __future__ import annotations

import numpy as np

from lfo_bt.skills.encoding import BadInput, EncoderContext, Segment, area_near, fit_line, residual_score, unit, vec3

from lfo_bt_push import PushSkill

__all__ = ["encode", "fit"]

MIN_POINTS = 3  #: fewer frames fit no line
MIN_PUSH_M = 0.01  #: [m] a push moves its object at least this far


REST_FRAMES = 10  #: the object's resting place is the median of its track over this many frames


def _displacement(segment: Segment, context: EncoderContext) -> np.ndarray:
    tgt = context.target
    if tgt.positions is not None:
        # only the push moves the object: where it rests after the release pause minus where it
        # rested before the grasp pause (medians: the track's noise averages out)
        g, r = context.grasp_frame, context.release_frame
        before = np.median(tgt.positions[max(0, g - REST_FRAMES):g + 1], axis=0)
        after = np.median(tgt.positions[r:r + REST_FRAMES + 1], axis=0)
        d = after - before
    else:
        d = segment.p[-1] - segment.p[0]
    return np.array([d[0], d[1], 0.0])


def encode(segment: Segment, context: EncoderContext) -> PushSkill:
    """Object, hand and its area (a push has no grasp to say them), the object's horizontal
    displacement's direction and length."""
    tgt = context.target
    if tgt.kind != "object":
        raise BadInput(context.demo.sensor.source, f"push: {tgt.name} is not a free object (a push slides one)")
    d = _displacement(segment, context)
    dist = float(np.linalg.norm(d))
    if dist < MIN_PUSH_M:
        raise BadInput(context.demo.sensor.source, f"push: {tgt.name} moved {dist * 100:.1f} cm, less than "
                                                   f"{MIN_PUSH_M * 100:.0f} cm: no push")
    g = context.grasp_frame
    at = [tgt.positions[g]] if tgt.positions is not None else [context.hand.p[g]]
    return PushSkill(object=tgt.name, hand=context.hand.hand, location=area_near(context, at),
                     direction=vec3(unit(d)), distance=dist)


def fit(segment: Segment, context: EncoderContext) -> float:
    """RMS distance of the hand's path from its best line, plus its height change (a push
    stays level), on the residual scale."""
    p = segment.p
    if len(p) < MIN_POINTS:
        return -1e3
    level = float(np.std(p[:, 2]))
    return residual_score(float(np.hypot(fit_line(p).rms, level)))
