"""The synthetic demonstrator: test data for the encoder, not part of it.

A person performing a GMR operation in a scene, as a body tracker sees it, with the ground
truth kept apart (:mod:`lfo_bt.synth.demonstrator`); the person's body
(:mod:`lfo_bt.synth.body`) and the tracker's noise (:mod:`lfo_bt.synth.noise`).

A task plugin adds an operation with the ``lfo_bt_synthetic_demonstrations`` hook: it
registers a :data:`PlanBuilder` returning a :class:`DemoPlan` (the hand's path in the scene,
the true task sequence and skills), built with the helpers below; :func:`synthesize` does the
rest exactly as for a built-in operation.
"""

from lfo_bt.synth.demonstrator import (
    OPERATIONS,
    RATE_HZ,
    DemoPlan,
    Move,
    PlanBuilder,
    Synthesis,
    demonstrators,
    min_jerk,
    scene_object,
    side_for,
    start_position,
    surface_point,
    synthesize,
)
from lfo_bt.synth.noise import NOISE_LEVELS

__all__ = ["OPERATIONS", "RATE_HZ", "NOISE_LEVELS", "Synthesis", "min_jerk", "synthesize", "DemoPlan", "Move",
           "PlanBuilder", "demonstrators", "scene_object", "surface_point", "side_for", "start_position"]
