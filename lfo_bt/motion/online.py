"""Jerk-limited online motion with ruckig: point-to-point moves, re-targeting, safe stops.

Why: toppra plans a whole path ahead of time; a control loop also needs motions that
start from *whatever state the robot is in now* (q, dq, ddq) – to re-target when a guard
fails, to join a planned trajectory smoothly, and above all to **stop** without a jerk
that would throw a held cup.  ruckig computes time-optimal jerk-limited profiles from any
state in microseconds, so it runs inside the control cycle.

Community edition only: we use state-to-state targets (position or velocity interface).
``InputParameter.intermediate_positions`` would send the problem to ruckig's cloud API;
this module never sets it, and :class:`OnlineMover` refuses to run if it is set.

Example (a 100 Hz control loop)::

    from lfo_bt.motion.online import OnlineMover
    mover = OnlineMover(rate_hz=100.0)
    mover.reset(q_now)                     # at rest; or reset(q, dq, ddq)
    mover.move_to(q_goal)                  # jerk-limited point-to-point
    while not mover.finished:
        q, dq, ddq = mover.update()        # one cycle: stream q to the backend
        if guard_failed:
            mover.stop()                   # smooth stop from the current state
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.errors import PlanningError
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays

__all__ = ["MotionState", "OnlineMover", "plan_point_to_point", "stop_trajectory", "JerkLimitedTrajectory"]

log = logging.getLogger("lfo_bt.motion")


@dataclass(frozen=True)
class MotionState:
    """Joint state of one control cycle."""

    q: np.ndarray  # [rad]
    dq: np.ndarray  # [rad/s]
    ddq: np.ndarray  # [rad/s²]


class JerkLimitedTrajectory:
    """A whole ruckig trajectory, for planning ahead (duration known before moving)."""

    def __init__(self, traj, joint_names: Sequence[str]):
        self._traj = traj
        self.joint_names = tuple(joint_names)
        self.duration = float(traj.duration)  # [s]

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q [rad], dq [rad/s]) at ``t`` [s], clamped to [0, duration]."""
        q, dq, _ = self._traj.at_time(min(max(float(t), 0.0), self.duration))
        return np.asarray(q), np.asarray(dq)

    def joint_targets(self, t: float) -> dict[str, float]:
        """Joint positions at ``t`` as {joint name: [rad]}, the shape backends stream."""
        q, _ = self.sample(t)
        return dict(zip(self.joint_names, map(float, q)))

    def sample_full(self, t: float) -> MotionState:
        q, dq, ddq = self._traj.at_time(min(max(float(t), 0.0), self.duration))
        return MotionState(np.asarray(q), np.asarray(dq), np.asarray(ddq))


def _limits(joint_names: Sequence[str], velocity_scale: float, acceleration_scale: float) -> dict[str, np.ndarray]:
    if not (0 < velocity_scale <= 1 and 0 < acceleration_scale <= 1):
        raise ValueError("scales must be in (0, 1]")
    lim = limits_arrays(joint_names)
    lim["velocity"] = lim["velocity"] * velocity_scale
    lim["acceleration"] = lim["acceleration"] * acceleration_scale
    lim["jerk"] = lim["jerk"] * acceleration_scale
    return lim


def _vec(x: Sequence[float] | np.ndarray | None, n: int, what: str) -> np.ndarray:
    if x is None:
        return np.zeros(n)
    a = np.asarray(x, float).ravel()
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be {n} finite values, got shape {a.shape}")
    return a


def _input(ruckig, lim: dict[str, np.ndarray], state: MotionState):
    n = len(state.q)
    inp = ruckig.InputParameter(n)
    inp.current_position = state.q.tolist()
    inp.current_velocity = state.dq.tolist()
    inp.current_acceleration = state.ddq.tolist()
    inp.max_velocity = lim["velocity"].tolist()
    inp.max_acceleration = lim["acceleration"].tolist()
    inp.max_jerk = lim["jerk"].tolist()
    return inp


def _check_result(ruckig, result, what: str) -> None:
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise PlanningError(f"ruckig could not compute the {what}: {result}")


def plan_point_to_point(
    q_start: Sequence[float] | np.ndarray,
    q_goal: Sequence[float] | np.ndarray,
    dq_start: Sequence[float] | np.ndarray | None = None,
    ddq_start: Sequence[float] | np.ndarray | None = None,
    joint_names: Sequence[str] = CONTROLLED_JOINTS,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
) -> JerkLimitedTrajectory:
    """Time-optimal jerk-limited, time-synchronized move to ``q_goal`` (at rest there).

    Raises :class:`PlanningError` if the goal is outside the joint position limits.
    """
    import ruckig

    n = len(joint_names)
    lim = _limits(joint_names, velocity_scale, acceleration_scale)
    goal = _vec(q_goal, n, "q_goal")
    if np.any(goal < lim["lower"]) or np.any(goal > lim["upper"]):
        bad = [joint_names[i] for i in np.where((goal < lim["lower"]) | (goal > lim["upper"]))[0]]
        raise PlanningError(f"goal outside joint limits: {bad}")
    state = MotionState(_vec(q_start, n, "q_start"), _vec(dq_start, n, "dq_start"), _vec(ddq_start, n, "ddq_start"))
    inp = _input(ruckig, lim, state)
    inp.target_position = goal.tolist()
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    traj = ruckig.Trajectory(n)
    _check_result(ruckig, ruckig.Ruckig(n).calculate(inp, traj), "point-to-point move")
    return JerkLimitedTrajectory(traj, joint_names)


def stop_trajectory(
    q: Sequence[float] | np.ndarray,
    dq: Sequence[float] | np.ndarray,
    ddq: Sequence[float] | np.ndarray | None = None,
    joint_names: Sequence[str] = CONTROLLED_JOINTS,
    acceleration_scale: float = 1.0,
) -> JerkLimitedTrajectory:
    """The fastest jerk-limited stop (zero velocity and acceleration) from a moving state.

    Uses ruckig's velocity interface with target velocity 0, each joint braking
    independently as fast as its acceleration and jerk limits allow (no synchronization:
    a stop should not be slowed down to keep the path shape).
    """
    import ruckig

    n = len(joint_names)
    lim = _limits(joint_names, 1.0, acceleration_scale)
    state = MotionState(_vec(q, n, "q"), _vec(dq, n, "dq"), _vec(ddq, n, "ddq"))
    inp = _input(ruckig, lim, state)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.synchronization = ruckig.Synchronization.No
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    traj = ruckig.Trajectory(n)
    _check_result(ruckig, ruckig.Ruckig(n).calculate(inp, traj), "stop")
    return JerkLimitedTrajectory(traj, joint_names)


class OnlineMover:
    """Per-cycle ruckig stepping for the control loop: :meth:`update` advances one period.

    Holds the commanded state; a new target (:meth:`move_to`, :meth:`stop`) takes effect
    from that state on the next :meth:`update`, so re-targeting mid-motion stays smooth
    (continuous position, velocity and acceleration).
    """

    def __init__(
        self,
        rate_hz: float = 100.0,
        joint_names: Sequence[str] = CONTROLLED_JOINTS,
        velocity_scale: float = 1.0,
        acceleration_scale: float = 1.0,
    ):
        import ruckig

        if rate_hz <= 0:
            raise ValueError("rate_hz must be positive")
        self._rk = ruckig
        self.joint_names = tuple(joint_names)
        self.n = len(self.joint_names)
        self.dt = 1.0 / rate_hz  # [s]
        self.lim = _limits(self.joint_names, velocity_scale, acceleration_scale)
        self._otg = ruckig.Ruckig(self.n, self.dt)
        self._inp = _input(ruckig, self.lim, MotionState(np.zeros(self.n), np.zeros(self.n), np.zeros(self.n)))
        self._out = ruckig.OutputParameter(self.n)
        self._active = False
        self.stopping = False
        self.time = 0.0  # time since the current target was set [s]

    # -- state --
    def reset(self, q, dq=None, ddq=None) -> None:
        """Set the current (measured or commanded) state; no motion until a target is set."""
        self._inp.current_position = _vec(q, self.n, "q").tolist()
        self._inp.current_velocity = _vec(dq, self.n, "dq").tolist()
        self._inp.current_acceleration = _vec(ddq, self.n, "ddq").tolist()
        self._active = False
        self.stopping = False

    @property
    def state(self) -> MotionState:
        i = self._inp
        return MotionState(np.array(i.current_position), np.array(i.current_velocity), np.array(i.current_acceleration))

    @property
    def finished(self) -> bool:
        """True when no target is active (reached, stopped, or never set)."""
        return not self._active

    # -- targets --
    def move_to(self, q_goal, dq_goal=None) -> None:
        """Jerk-limited move to ``q_goal`` (optionally arriving with ``dq_goal``)."""
        goal = _vec(q_goal, self.n, "q_goal")
        if np.any(goal < self.lim["lower"]) or np.any(goal > self.lim["upper"]):
            raise PlanningError("goal outside joint limits")
        inp = self._inp
        inp.control_interface = self._rk.ControlInterface.Position
        inp.synchronization = self._rk.Synchronization.Time
        inp.target_position = goal.tolist()
        inp.target_velocity = _vec(dq_goal, self.n, "dq_goal").tolist()
        inp.target_acceleration = [0.0] * self.n
        self._active, self.stopping, self.time = True, False, 0.0

    def stop(self) -> None:
        """Brake to rest from the current state, as fast as the limits allow."""
        inp = self._inp
        inp.control_interface = self._rk.ControlInterface.Velocity
        inp.synchronization = self._rk.Synchronization.No
        inp.target_velocity = [0.0] * self.n
        inp.target_acceleration = [0.0] * self.n
        self._active, self.stopping, self.time = True, True, 0.0

    def update(self) -> MotionState:
        """Advance one control period; returns the commanded state for this cycle."""
        if not self._active:
            return self.state
        if getattr(self._inp, "intermediate_positions", None):
            raise PlanningError("intermediate_positions is set: that needs ruckig's cloud API; refused")
        result = self._otg.update(self._inp, self._out)
        _check_result(self._rk, result, "stop" if self.stopping else "move")
        self._out.pass_to_input(self._inp)
        self.time += self.dt
        if result == self._rk.Result.Finished:
            self._active = False
        return MotionState(np.array(self._out.new_position), np.array(self._out.new_velocity), np.array(self._out.new_acceleration))
