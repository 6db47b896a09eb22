"""Encoder daemon of RV-OR (paper Sec. IV-C): pushing a hinged part onto its stop; force direction = the motion the stop absorbs.

The mechanics are shared with the other daemons in :mod:`lfo_bt.encoder.daemons`.
"""

from __future__ import annotations

from lfo_bt.encoder import daemons
from lfo_bt.encoder.segment import EncoderContext, Segment

__all__ = ["encode", "fit"]


def encode(segment: Segment, context: EncoderContext):
    """Fill this task's skill parameters from its demonstration segment."""
    return daemons.attaching_axis(segment, context)


def fit(segment: Segment, context: EncoderContext) -> float:
    """How well the segment fits this task (higher is better)."""
    return daemons.fit_neutral(segment, context)
