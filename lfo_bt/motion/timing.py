"""Joint path → time-optimal trajectory under velocity and acceleration limits (toppra).

Why: IK gives a *geometric* joint path (one configuration per Cartesian waypoint).  The
backend needs joint targets at a fixed control rate that never ask a joint to move faster
or accelerate harder than we allow.  toppra (reachability analysis) finds the fastest
timing along the path under those limits; we

1. smooth the path: duplicate waypoints are dropped, the path is parameterized by joint-
   space chord length and interpolated with a natural cubic spline (rest at both ends comes from toppra: path speed 0 there)
   (optionally a smoothing spline when the waypoints are noisy);
2. run toppra with joint velocity + acceleration constraints;
3. refuse ``None`` (toppra's "infeasible") with :class:`PlanningError`, and **check the
   sampled trajectory** against the limits: toppra's constant-acceleration parametrizer
   can overshoot slightly between grid points, so on a violation we retry with the limits
   scaled down (0.97, 0.94, ...) before giving up.

Example::

    from lfo_bt.motion.timing import time_parameterize
    traj = time_parameterize(Q)          # Q: (N, 17) joint path, CONTROLLED_JOINTS order
    traj.duration                        # [s]
    q, dq = traj.sample(0.5)             # [rad], [rad/s] at t = 0.5 s
    for t, q, dq in traj.stream(rate_hz=100.0): ...
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import math
import sys
import threading
import types
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.errors import PlanningError
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays

__all__ = ["TimedTrajectory", "LimitReport", "smooth_path", "time_parameterize", "check_limits"]

log = logging.getLogger("lfo_bt.motion")


@dataclass(frozen=True)
class LimitReport:
    """Largest use of each limit over a sampled trajectory (1.0 = exactly at the limit)."""

    velocity_ratio: float
    acceleration_ratio: float
    position_ok: bool
    worst_joint: str

    def ok(self, tolerance: float = 1e-3) -> bool:
        return self.position_ok and self.velocity_ratio <= 1 + tolerance and self.acceleration_ratio <= 1 + tolerance


class TimedTrajectory:
    """A timed joint trajectory: ``sample(t) -> (q, dq)``, clamped to [0, duration].

    Wraps toppra's spline; ``joint_names`` gives the column order.
    """

    def __init__(self, spline, joint_names: Sequence[str], limits: dict[str, np.ndarray]):
        self._spline = spline
        self.joint_names = tuple(joint_names)
        self.duration = float(spline.duration)  # [s]
        self.limits = limits

    def _t(self, t: float | np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(t, float), 0.0, self.duration)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions [rad] and velocities [rad/s] at time ``t`` [s]."""
        tt = self._t(t)
        return np.asarray(self._spline(tt)), np.asarray(self._spline(tt, 1))

    def joint_targets(self, t: float) -> dict[str, float]:
        """Joint positions at ``t`` as {joint name: [rad]}, the shape backends stream."""
        q, _ = self.sample(t)
        return dict(zip(self.joint_names, map(float, q)))

    def sample_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq, ddq) at many times, each (len(ts), dof)."""
        tt = self._t(ts)
        return np.asarray(self._spline(tt)), np.asarray(self._spline(tt, 1)), np.asarray(self._spline(tt, 2))

    def at_rate(self, rate_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Samples at a control rate: times [s] (0, 1/rate, ..., ending exactly at duration), q, dq."""
        if rate_hz <= 0:
            raise ValueError("rate_hz must be positive")
        n = max(1, int(math.ceil(self.duration * rate_hz - 1e-9)))
        ts = np.minimum(np.arange(n + 1) / rate_hz, self.duration)
        q, dq, _ = self.sample_many(ts)
        return ts, q, dq

    def stream(self, rate_hz: float) -> Iterator[tuple[float, np.ndarray, np.ndarray]]:
        """Yield (t, q, dq) at ``rate_hz``, the last sample at ``duration``."""
        ts, q, dq = self.at_rate(rate_hz)
        for i, t in enumerate(ts):
            yield float(t), q[i], dq[i]

    @property
    def q_start(self) -> np.ndarray:
        return self.sample(0.0)[0]

    @property
    def q_end(self) -> np.ndarray:
        return self.sample(self.duration)[0]



class _DeferredPyplot(types.ModuleType):
    """Stands in for ``matplotlib.pyplot`` until one of its attributes is read.

    The first read imports the real pyplot, puts it back in ``sys.modules`` (later imports
    get the real module) and copies its namespace here, so a module that bound this
    stand-in at import (toppra's ``plt``) plots as it would have.
    """

    def __getattr__(self, name: str):
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        real = importlib.import_module(self.__name__)
        self.__dict__.update({k: v for k, v in vars(real).items() if k not in ("__spec__", "__loader__")})
        return getattr(real, name)


def _defer_pyplot() -> None:
    """Make ``matplotlib.pyplot`` load on first use instead of on ``import toppra``.

    toppra imports ``matplotlib.pyplot`` at module level (``toppra/algorithm/algorithm.py``)
    although only its plotting helpers use it.  That import costs over a second of CPU, paid
    by the first path a run times, that is while the tree runs (py-spy on the cup example:
    a quarter of the planning thread's samples).  Until then a :class:`_DeferredPyplot`
    stands in for it.  (:class:`importlib.util.LazyLoader` cannot: the import statement reads
    the module's ``__spec__``, which loads it.)  Nothing is done when pyplot is already
    imported or matplotlib is not installed.
    """
    if "matplotlib.pyplot" in sys.modules:
        return
    try:
        spec = importlib.util.find_spec("matplotlib.pyplot")
    except ImportError:
        return
    if spec is None:
        return
    stand_in = _DeferredPyplot(spec.name)
    stand_in.__spec__ = spec
    sys.modules[spec.name] = stand_in
    parent = sys.modules.get("matplotlib")  # imported by find_spec; `import matplotlib.pyplot` reads the attribute
    if parent is not None:
        parent.pyplot = stand_in


def _toppra():
    """``toppra``, imported without its eager ``matplotlib.pyplot`` (see :func:`_defer_pyplot`)."""
    if "toppra" not in sys.modules:
        _defer_pyplot()
    import toppra

    return toppra


def preload() -> threading.Thread:
    """Import toppra (and scipy's interpolation under it, 0.8–1 s) in a daemon thread now.

    ``lfo-bt run`` calls this before it builds the scene, so the import overlaps the build
    instead of stalling the tree at its first timed path: a one-time cost of the process,
    counted in the launch (``benchmarks/bench_launch.py``), not in the run's real-time
    factor.  A path timed before the thread ends waits for it on the import lock.
    """

    def load() -> None:
        try:
            _toppra()
            import toppra.algorithm  # noqa: F401
            import toppra.constraint  # noqa: F401
        except Exception:  # the first timed path raises it where it can be reported
            pass

    t = threading.Thread(target=load, name="lfo-bt toppra import", daemon=True)
    t.start()
    return t


def smooth_path(waypoints: np.ndarray, smoothing: float = 0.0, min_spacing: float = 1e-6):
    """A cubic spline through (or near) joint waypoints, at rest at both ends.

    The path parameter is the cumulative joint-space distance (so equal parameter steps are
    equal joint motion, which keeps toppra's grid well-spread).  ``smoothing`` > 0 [rad]
    lets a smoothing spline deviate that much (RMS) from noisy waypoints.  Returns a
    ``toppra.SplineInterpolator``-compatible object and the parameter values.
    """
    ta = _toppra()

    W = np.asarray(waypoints, float)
    if W.ndim != 2 or W.shape[0] < 2:
        raise ValueError(f"need at least 2 waypoints as an (N, dof) array, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ValueError("waypoints contain non-finite values")
    keep = [0]
    for i in range(1, len(W)):
        if np.linalg.norm(W[i] - W[keep[-1]]) > min_spacing:
            keep.append(i)
    W = W[keep]
    if len(W) < 2:
        raise PlanningError("path has no motion: all waypoints coincide")
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(W, axis=0), axis=1))])
    if smoothing > 0 and len(W) >= 5:
        from scipy.interpolate import make_smoothing_spline

        # choose the smoothing per joint by a short search on the residual (RMS ≤ smoothing)
        Ws = np.empty_like(W)
        for j in range(W.shape[1]):
            y = W[:, j]
            best = y
            for lam in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2):
                fit = make_smoothing_spline(ss, y, lam=lam * ss[-1] ** 3)(ss)
                if math.sqrt(float(np.mean((fit - y) ** 2))) > smoothing:
                    break
                best = fit
            Ws[:, j] = best
        Ws[0], Ws[-1] = W[0], W[-1]  # ends stay exact
        W = Ws
    # not "clamped": a zero path derivative at the ends is a singular point for toppra (any
    # path speed looks feasible there) and made the sampled acceleration overshoot ~2×.
    return ta.SplineInterpolator(ss, W, bc_type="natural"), ss


def check_limits(
    traj: TimedTrajectory,
    dt: float = 0.002,
    vel_scale: float = 1.0,
    acc_scale: float = 1.0,
) -> LimitReport:
    """Sample ``traj`` every ``dt`` [s] and compare with its limits (× the scales)."""
    ts = np.linspace(0.0, traj.duration, max(3, int(traj.duration / dt) + 1))
    q, dq, ddq = traj.sample_many(ts)
    lim = traj.limits
    v_ratio = np.max(np.abs(dq), axis=0) / (lim["velocity"] * vel_scale)
    a_ratio = np.max(np.abs(ddq), axis=0) / (lim["acceleration"] * acc_scale)
    pos_ok = bool(np.all(q >= lim["lower"] - 1e-6) and np.all(q <= lim["upper"] + 1e-6))
    worst = int(np.argmax(np.maximum(v_ratio, a_ratio)))
    return LimitReport(float(v_ratio.max()), float(a_ratio.max()), pos_ok, traj.joint_names[worst])


def time_parameterize(
    waypoints: np.ndarray,
    joint_names: Sequence[str] = CONTROLLED_JOINTS,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
    smoothing: float = 0.0,
    gridpoints: int | None = None,
    max_retries: int = 4,
) -> TimedTrajectory:
    """Time-optimal trajectory along a joint path, at rest at both ends.

    ``waypoints`` (N, dof) [rad] in the order of ``joint_names``; limits come from
    :func:`lfo_bt.motion.kinematics.joint_limits`, scaled by ``velocity_scale`` /
    ``acceleration_scale`` (≤ 1 to move gently, e.g. while holding a full cup).  The
    result is verified against the *unscaled-by-retry* limits at 2 ms resolution.
    Raises :class:`PlanningError` if toppra finds no parameterization, the spline leaves
    the position limits, or the limits stay violated after ``max_retries``.
    """
    ta = _toppra()
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    if not (0 < velocity_scale <= 1 and 0 < acceleration_scale <= 1):
        raise ValueError("velocity_scale and acceleration_scale must be in (0, 1]")
    W = np.asarray(waypoints, float)
    if W.ndim != 2 or W.shape[1] != len(joint_names):
        raise ValueError(f"waypoints must be (N, {len(joint_names)}), got {W.shape}")
    lim = limits_arrays(joint_names)
    lim = dict(lim, velocity=lim["velocity"] * velocity_scale, acceleration=lim["acceleration"] * acceleration_scale)
    if np.any(W < lim["lower"] - 1e-6) or np.any(W > lim["upper"] + 1e-6):
        bad = [joint_names[j] for j in np.where((W < lim["lower"] - 1e-6) | (W > lim["upper"] + 1e-6))[1]]
        raise PlanningError(f"path waypoints outside joint limits: {sorted(set(bad))}")
    path, ss = smooth_path(W, smoothing)
    n_grid = gridpoints or int(min(400, max(100, 2 * len(ss))))
    grid = np.linspace(0.0, ss[-1], n_grid)
    scale = 1.0
    report = None
    for attempt in range(max_retries + 1):
        v = lim["velocity"] * scale
        a = lim["acceleration"] * scale
        pc_v = constraint.JointVelocityConstraint(np.column_stack([-v, v]))
        # interpolation discretization: ~3× smaller overshoot between gridpoints than collocation
        pc_a = constraint.JointAccelerationConstraint(
            np.column_stack([-a, a]), discretization_scheme=constraint.DiscretizationType.Interpolation
        )
        inst = algo.TOPPRA([pc_v, pc_a], path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        spline = inst.compute_trajectory(0.0, 0.0)
        if spline is None:
            raise PlanningError("toppra found no feasible time parameterization (path infeasible under the limits)")
        traj = TimedTrajectory(spline, joint_names, lim)
        report = check_limits(traj)
        if not report.position_ok:
            raise PlanningError("smoothed path leaves the joint position limits; add waypoints or reduce smoothing")
        if report.ok():
            return traj
        log.debug("toppra attempt %d over limits (v %.3f, a %.3f); retrying", attempt, report.velocity_ratio, report.acceleration_ratio)
        scale *= 0.97 / max(report.velocity_ratio, report.acceleration_ratio, 1.0)
    raise PlanningError(
        f"trajectory exceeds limits after {max_retries} retries: velocity ×{report.velocity_ratio:.3f}, "
        f"acceleration ×{report.acceleration_ratio:.3f} (worst {report.worst_joint})"
    )
