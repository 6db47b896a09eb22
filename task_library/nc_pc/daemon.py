"""Encoder daemon of NC-PC (paper Sec. IV-C): placing; the force direction is the motion the contact absorbs (-Δv of the hand over the last centimetres).

The mechanics are shared with the other daemons in :mod:`lfo_bt.encoder.daemons`.
"""

from __future__ import annotations

from lfo_bt.encoder import daemons
from lfo_bt.encoder.segment import EncoderContext, Segment

__all__ = ["encode", "fit"]


def encode(segment: Segment, context: EncoderContext):
    """Fill this task's skill parameters from its demonstration segment."""
    return daemons.detaching_axis(segment, context)


def fit(segment: Segment, context: EncoderContext) -> float:
    """How well the segment fits this task (higher is better)."""
    return daemons.fit_neutral(segment, context)
