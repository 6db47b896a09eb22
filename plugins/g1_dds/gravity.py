"""Gravity feed-forward: the joint torques that hold the G1's upper body against its weight.

Why: a real G1's motors feel gravity; the MuJoCo scene hides it (``gravcomp`` on the robot's
bodies), so a position servo there never sags.  Over DDS we send ``tau_ff = g(q)`` with every
command, computed by Pinocchio from the same URDF the kinematics use (fixed pelvis, upright),
and the emulator by default simulates gravity on the robot like the real thing.  What the
robot holds (a cup) is not in the model: its weight is left to the position gains.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lfo_bt.motion.kinematics import kinematics_urdf

__all__ = ["GravityModel"]


class GravityModel:
    """g(q) [N m] for the joints ``names`` (any subset of the upper body's), in that order."""

    def __init__(self, names: Sequence[str]):
        import pinocchio as pin

        self._pin = pin
        self.model = pin.buildModelFromUrdf(str(kinematics_urdf()))  # fixed base: the pelvis
        self.data = self.model.createData()
        by_name = {self.model.names[i]: i for i in range(1, self.model.njoints)}
        missing = [n for n in names if n not in by_name]
        if missing:
            raise KeyError(f"no joints {missing} in the kinematics model")
        self._q_idx = np.array([self.model.joints[by_name[n]].idx_q for n in names])
        self._v_idx = np.array([self.model.joints[by_name[n]].idx_v for n in names])
        self._q = pin.neutral(self.model)

    def torques(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques at positions ``q`` [rad] (same order as ``names``)."""
        self._q[self._q_idx] = q
        g = self._pin.computeGeneralizedGravity(self.model, self.data, self._q)
        return np.asarray(g)[self._v_idx]
