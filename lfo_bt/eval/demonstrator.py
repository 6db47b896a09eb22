"""The one place the evaluator imports the synthetic demonstrator from.

The demonstrator is test data, not the encoder, and is moving from ``lfo_bt.encoder.synth``
to ``lfo_bt.synth``; this module takes whichever is installed so the rest of
:mod:`lfo_bt.eval` never names either.
"""

from __future__ import annotations

try:  # the demonstrator's new home
    from lfo_bt.synth import OPERATIONS, synthesize  # type: ignore[attr-defined]
except ImportError:  # before the move
    from lfo_bt.encoder.synth import OPERATIONS, synthesize

__all__ = ["OPERATIONS", "synthesize"]
