"""The core things the evaluator needs, imported here and nowhere else in :mod:`lfo_bt.eval`:
the synthetic demonstrator (:mod:`lfo_bt.synth`) and a scene's environment model
(:mod:`lfo_bt.scene`)."""

from __future__ import annotations

from lfo_bt.scene import load_environment
from lfo_bt.synth import OPERATIONS, synthesize

__all__ = ["OPERATIONS", "synthesize", "load_environment"]
