"""The synthetic demonstration of ``push`` (registered with ``lfo_bt_synthetic_demonstrations``).

A person pushes the cup to their left with the right palm: the hand comes down behind the
cup (its right side), pauses at contact, slides it 8–14 cm along a straight line a little
off their left, pauses, and withdraws.  Only the geometry is written here; the body, the
timing of the reach and the retreat, the tracker noise, the camera and the object track are
:func:`lfo_bt.synth.synthesize`'s, as for every built-in operation.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.synth import DemoPlan, Move, scene_object, start_position, surface_point

__all__ = ["push_cup", "PALM_BEHIND_M"]

#: The palm centre is this far behind the cup's centre at contact [m] (a cup's radius plus
#: half a hand's thickness).
PALM_BEHIND_M = 0.05
CUP_CENTRE_M = 0.045  #: the cup's centre above its surface [m]


def push_cup(env: EnvironmentModel, rng: np.random.Generator, base: np.ndarray, yaw: float) -> DemoPlan:
    cup = scene_object(env, "cup")
    area = env.area(cup.area)
    known = start_position(env, cup.name)
    c0 = surface_point(area, rng, CUP_CENTRE_M, near=known) if known is not None else surface_point(area, rng, CUP_CENTRE_M)
    heading = yaw + math.pi / 2 + float(rng.uniform(-0.2, 0.2))  # to the person's left, give or take
    d = np.array([math.cos(heading), math.sin(heading), 0.0])
    distance = float(rng.uniform(0.08, 0.14))
    wobble = float(rng.uniform(-0.004, 0.004))  # a hand is not a ruler
    side = np.cross([0.0, 0.0, 1.0], d)
    dur = float(rng.uniform(0.9, 1.4))

    def path(s: np.ndarray) -> np.ndarray:
        return np.outer(s, distance * d) + np.outer(np.sin(np.pi * s), wobble * side)

    def truth(t, p, bounds):
        return {"push": {"object": cup.name, "hand": "right", "location": area.name,
                         "direction": d.tolist(), "distance": distance}}

    return DemoPlan(
        instruction="Push the red cup to the left.", hand="right", target=cup.name, target_is_articulation=False,
        start=c0 - PALM_BEHIND_M * d, moves=[Move(0.0, dur, path)], sequence=["push"], boundaries=[],
        skills=truth, grasp_location=area.name, release_location=area.name, attributes=dict(cup.attributes),
        grasp_type="none", grip_offset=tuple((PALM_BEHIND_M * d).tolist()),
    )
