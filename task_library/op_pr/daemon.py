"""Encoder daemon of OP-PR (paper Sec. IV-C): pulling a drawer off its stop: the force direction is the hand's displacement from the grasp pause.
"""

from __future__ import annotations

from lfo_bt.model.skills import DetachingAxisSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, force_direction


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> DetachingAxisSkill:
    """Table I "detaching axis": the force direction (:func:`force_direction`); the
    magnitude is the skill model's default, overridable at execution."""
    return DetachingAxisSkill(axis=force_direction(segment, context))


def fit(segment: Segment, context: EncoderContext) -> float:
    """A contact transition says nothing about the shape of the path: neutral (0 on the
    residual scale of :func:`lfo_bt.skills.encoding.residual_score`)."""
    return 0.0
