"""The synthetic demonstrator: test data for the encoder, not part of it.

A person performing a GMR operation in a scene, as a body tracker sees it, with the ground
truth kept apart (:mod:`lfo_bt.synth.demonstrator`); the person's body
(:mod:`lfo_bt.synth.body`) and the tracker's noise (:mod:`lfo_bt.synth.noise`).
"""

from lfo_bt.synth.demonstrator import OPERATIONS, RATE_HZ, Synthesis, min_jerk, synthesize
from lfo_bt.synth.noise import NOISE_LEVELS

__all__ = ["OPERATIONS", "RATE_HZ", "NOISE_LEVELS", "Synthesis", "min_jerk", "synthesize"]
