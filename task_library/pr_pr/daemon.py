"""Encoder daemon of PR-PR (paper Sec. IV-C): line fit of the manipulation; distance along it; force only in the orthogonal plane.

The mechanics are shared with the other daemons in :mod:`lfo_bt.encoder.daemons`.
"""

from __future__ import annotations

from lfo_bt.encoder import daemons
from lfo_bt.encoder.segment import EncoderContext, Segment

__all__ = ["encode", "fit"]


def encode(segment: Segment, context: EncoderContext):
    """Fill this task's skill parameters from its demonstration segment."""
    return daemons.line(segment, context)


def fit(segment: Segment, context: EncoderContext) -> float:
    """How well the segment fits this task (higher is better)."""
    return daemons.fit_line_score(segment, context)
