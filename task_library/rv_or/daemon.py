"""Encoder daemon of RV-OR (paper Sec. IV-C): closing a door onto its stop: the force direction is the hand's displacement into the release pause.
"""

from __future__ import annotations

from lfo_bt.model.skills import AttachingAxisSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, force_direction


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> AttachingAxisSkill:
    """Table I "attaching axis": the force direction (:func:`force_direction`); the
    magnitude is the skill model's default, overridable at execution."""
    return AttachingAxisSkill(axis=force_direction(segment, context))


def fit(segment: Segment, context: EncoderContext) -> float:
    """A contact transition says nothing about the shape of the path: neutral (0 on the
    residual scale of :func:`lfo_bt.skills.encoding.residual_score`)."""
    return 0.0
