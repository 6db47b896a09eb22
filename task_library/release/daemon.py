"""Encoder daemon of release (paper Table II): the area where the hand lets go.
"""

from __future__ import annotations

from lfo_bt.model.skills import ReleaseSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, area_near


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> ReleaseSkill:
    """A handle is let go at its handle area; a free object at the area under the hand (or the object)."""
    tgt = context.target
    r = context.release_frame
    if tgt.kind == "articulation" and context.environment is not None:
        return ReleaseSkill(location=context.environment.articulation(tgt.name).handle_area)
    pts = [context.hand.p[r]] + ([tgt.positions[r]] if tgt.positions is not None else [])
    return ReleaseSkill(location=area_near(context, pts))


def fit(segment: Segment, context: EncoderContext) -> float:
    """A release has no path shape: neutral (0 on the
    residual scale of :func:`lfo_bt.skills.encoding.residual_score`)."""
    return 0.0
