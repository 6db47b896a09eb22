"""What stands between the decoder's targets and a real robot's motors.

Every command the ``g1-dds`` backend sends passes :class:`CommandLimiter`:

* **position** — a target outside the joint's URDF range is clipped to it;
* **velocity** — a waist or arm target may not move faster from the previous one sent than the
  joint's planning velocity cap (``lfo_bt.motion.kinematics``; the planner itself uses at most
  half of it) allows over the time since that command; the fingers are exempt: a grasp closes
  them in one step and their torque limit sets their speed;
* **torque** — the torque the motor law would ask now, kp·(q* − q) + kd·(0 − dq) + tau_ff with
  the latest measured state, may not exceed the motor's limit: q* is pulled toward q until it
  does (the same torque the motor would saturate at, but decided on our side).

Each clip is counted per joint with its largest excess, and the counts go into the run report
(``report["backend"]["limits"]``).  :class:`RateLimiter` caps how often a command leaves.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.motion.kinematics import joint_limits

from plugins.g1_dds.joints import gains, torque_limit

__all__ = ["CommandLimiter", "RateLimiter", "ClipStats"]


@dataclass
class ClipStats:
    """How often one kind of limit changed a command, per joint, and by how much at most."""

    unit: str
    commands: dict[str, int] = field(default_factory=dict)
    max_excess: dict[str, float] = field(default_factory=dict)

    def add(self, joint: str, excess: float) -> None:
        self.commands[joint] = self.commands.get(joint, 0) + 1
        self.max_excess[joint] = max(self.max_excess.get(joint, 0.0), float(excess))

    def report(self) -> dict[str, dict[str, float]]:
        return {j: {"commands": n, f"max_excess_{self.unit}": round(self.max_excess[j], 6)} for j, n in sorted(self.commands.items())}


class CommandLimiter:
    """Position, velocity and torque limits for the joints ``names`` (one array order)."""

    def __init__(self, names: Sequence[str]):
        self.names = tuple(names)
        lim = joint_limits(self.names)
        self.lower = np.array([lim[n].lower for n in self.names])
        self.upper = np.array([lim[n].upper for n in self.names])
        self.velocity = np.array([np.inf if "_hand_" in n else lim[n].velocity for n in self.names])
        g = [gains(n) for n in self.names]
        self.kp = np.array([x.kp for x in g])
        self.kd = np.array([x.kd for x in g])
        self.tau_max = np.array([torque_limit(n) for n in self.names])
        self.position = ClipStats("rad")
        self.speed = ClipStats("rad_per_s")
        self.torque = ClipStats("n_m")

    def clip_position(self, q: np.ndarray) -> np.ndarray:
        """Targets inside the joints' ranges; each clip is counted."""
        out = np.clip(q, self.lower, self.upper)
        for i in np.flatnonzero(out != q):
            self.position.add(self.names[i], abs(float(q[i] - out[i])))
        return out

    def limit(self, q_target: np.ndarray, q_prev_sent: np.ndarray, dt_s: float, q_meas: np.ndarray, dq_meas: np.ndarray,
              tau_ff: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The target to send and its feed-forward torque, after the velocity and torque limits."""
        q = np.array(q_target, float)
        tau = np.zeros_like(q) if tau_ff is None else np.clip(tau_ff, -self.tau_max, self.tau_max)
        step = self.velocity * max(dt_s, 1e-4)
        lo, hi = q_prev_sent - step, q_prev_sent + step
        clipped = np.clip(q, lo, hi)
        for i in np.flatnonzero(clipped != q):
            self.speed.add(self.names[i], abs(float(q[i] - q_prev_sent[i])) / max(dt_s, 1e-4) - self.velocity[i])
        q = clipped
        # the torque the motor law would ask with the newest measured state
        tau_pd = self.kp * (q - q_meas) - self.kd * dq_meas + tau
        over = np.abs(tau_pd) > self.tau_max
        if over.any():
            bound = np.sign(tau_pd) * self.tau_max
            q_ok = q_meas + (bound + self.kd * dq_meas - tau) / self.kp
            for i in np.flatnonzero(over):
                self.torque.add(self.names[i], abs(float(tau_pd[i])) - self.tau_max[i])
            q = np.where(over, q_ok, q)
            q = np.clip(q, self.lower, self.upper)
        return q, tau

    def report(self) -> dict[str, dict[str, dict[str, float]]]:
        return {"position_clipped": self.position.report(), "velocity_limited": self.speed.report(), "torque_limited": self.torque.report()}


class RateLimiter:
    """At most one command every ``1 / max_rate_hz`` seconds; refused sends are counted."""

    def __init__(self, max_rate_hz: float):
        self.min_interval_s = 1.0 / max_rate_hz
        self.last_s = -np.inf
        self.refused = 0

    def allow(self, now_s: float) -> bool:
        if now_s - self.last_s < self.min_interval_s:
            self.refused += 1
            return False
        self.last_s = now_s
        return True
