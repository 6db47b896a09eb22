"""toppra timing and ruckig online moves: limits respected, optimal-ish, smooth stops."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("toppra")
pytest.importorskip("ruckig")

from lfo_bt.errors import PlanningError  # noqa: E402
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays  # noqa: E402
from lfo_bt.motion.online import OnlineMover, plan_point_to_point, stop_trajectory  # noqa: E402
from lfo_bt.motion.timing import check_limits, time_parameterize  # noqa: E402

N = len(CONTROLLED_JOINTS)
LIM = limits_arrays()
IDX = {n: i for i, n in enumerate(CONTROLLED_JOINTS)}


def _bang_bang_time(d: float, v: float, a: float) -> float:
    """Minimum time to move distance d from rest to rest with |v|≤v, |a|≤a [s]."""
    d = abs(d)
    if d <= v * v / a:
        return 2.0 * math.sqrt(d / a)
    return d / v + v / a


def _wiggly_path(n: int = 100) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    W = np.zeros((n, N))
    for j in range(3, N):
        W[:, j] = 0.4 * np.sin(2 * np.pi * s * (1 + j % 3)) * 4 * s * (1 - s)
    W[:, IDX["right_elbow_joint"]] += 0.8 * s
    return W


def _sampled(traj, dt=0.001):
    ts = np.arange(0.0, traj.duration, dt)
    return traj.sample_many(ts)


def test_straight_line_is_time_optimal():
    """On a straight joint line the optimum is the limiting joint's bang-bang profile."""
    q0 = np.zeros(N)
    q1 = q0.copy()
    q1[IDX["right_elbow_joint"]] = 1.0
    q1[IDX["right_shoulder_pitch_joint"]] = -0.5
    q1[IDX["waist_yaw_joint"]] = 0.6
    traj = time_parameterize(np.array([q0, q1]))
    bound = max(_bang_bang_time(q1[i] - q0[i], LIM["velocity"][i], LIM["acceleration"][i]) for i in range(N))
    assert bound <= traj.duration <= 1.03 * bound
    q, dq, ddq = _sampled(traj)
    assert np.all(np.abs(dq) <= LIM["velocity"] * 1.001)
    assert np.all(np.abs(ddq) <= LIM["acceleration"] * 1.001)


def test_curved_path_respects_limits_and_bounds():
    W = _wiggly_path()
    traj = time_parameterize(W)
    q, dq, ddq = _sampled(traj)
    assert np.all(np.abs(dq) <= LIM["velocity"] * 1.001)
    assert np.all(np.abs(ddq) <= LIM["acceleration"] * 1.001)
    assert check_limits(traj).ok()
    # endpoints exact and at rest
    np.testing.assert_allclose(traj.q_start, W[0], atol=1e-9)
    np.testing.assert_allclose(traj.q_end, W[-1], atol=1e-9)
    assert np.max(np.abs(traj.sample(0.0)[1])) < 1e-6 and np.max(np.abs(traj.sample(traj.duration)[1])) < 1e-6
    # passes near every waypoint (the spline interpolates them)
    dists = [np.min(np.max(np.abs(q - w), axis=1)) for w in W]
    assert max(dists) < 0.01
    # lower bound: each joint must at least cover its total variation at top speed;
    # upper bound: stop-and-go through every waypoint is feasible, the optimum must beat it
    lower = max(np.sum(np.abs(np.diff(W[:, i]))) / LIM["velocity"][i] for i in range(N))
    stop_go = sum(
        max(_bang_bang_time(W[k + 1, i] - W[k, i], LIM["velocity"][i], LIM["acceleration"][i]) for i in range(N))
        for k in range(len(W) - 1)
    )
    assert lower <= traj.duration < 0.5 * stop_go


def test_scaled_limits_slow_down_and_hold():
    W = _wiggly_path(30)
    fast = time_parameterize(W)
    slow = time_parameterize(W, velocity_scale=0.5, acceleration_scale=0.25)
    assert slow.duration > 1.5 * fast.duration
    _, dq, ddq = _sampled(slow)
    assert np.all(np.abs(ddq) <= 0.25 * LIM["acceleration"] * 1.001)


def test_control_rate_sampling():
    traj = time_parameterize(_wiggly_path(20))
    ts, q, dq = traj.at_rate(100.0)
    assert ts[0] == 0.0 and ts[-1] == pytest.approx(traj.duration)
    assert np.all(np.diff(ts) <= 0.01 + 1e-12)
    np.testing.assert_allclose(q[-1], traj.q_end)
    assert len(list(traj.stream(100.0))) == len(ts)


def test_bad_paths_are_refused():
    with pytest.raises(ValueError):
        time_parameterize(np.zeros((1, N)))
    with pytest.raises(PlanningError, match="no motion"):
        time_parameterize(np.zeros((5, N)))
    bad = np.zeros((2, N))
    bad[1, IDX["waist_roll_joint"]] = 1.0  # limit is ±0.52 rad
    with pytest.raises(PlanningError, match="outside joint limits"):
        time_parameterize(bad)


def test_ruckig_point_to_point_within_limits():
    q0 = np.zeros(N)
    q1 = q0.copy()
    q1[IDX["left_elbow_joint"]] = 1.2
    q1[IDX["left_wrist_yaw_joint"]] = -0.8
    traj = plan_point_to_point(q0, q1)
    ts = np.linspace(0.0, traj.duration, 400)
    S = [traj.sample_full(t) for t in ts]
    dq = np.array([s.dq for s in S])
    ddq = np.array([s.ddq for s in S])
    assert np.all(np.abs(dq) <= LIM["velocity"] + 1e-9)
    assert np.all(np.abs(ddq) <= LIM["acceleration"] + 1e-9)
    np.testing.assert_allclose(S[-1].q, q1, atol=1e-9)
    # jerk-limited is slower than bang-bang, but not by much
    bb = _bang_bang_time(1.2, LIM["velocity"][IDX["left_elbow_joint"]], LIM["acceleration"][IDX["left_elbow_joint"]])
    assert bb < traj.duration < 1.3 * bb


def test_online_mover_reaches_goal_then_stops_smoothly_midway():
    rate = 200.0
    q0 = np.zeros(N)
    q1 = q0.copy()
    q1[IDX["right_shoulder_pitch_joint"]] = -1.0
    mover = OnlineMover(rate_hz=rate)
    mover.reset(q0)
    mover.move_to(q1)
    states = []
    for _ in range(10_000):
        states.append(mover.update())
        if len(states) == 60:  # moving fast: stop now
            mover.stop()
        if mover.finished:
            break
    assert mover.finished and mover.stopping
    last = states[-1]
    assert np.max(np.abs(last.dq)) < 1e-9 and np.max(np.abs(last.ddq)) < 1e-9
    dq = np.array([s.dq for s in states])
    ddq = np.array([s.ddq for s in states])
    assert np.max(np.abs(dq[59])) > 1.0  # it was really moving when told to stop
    assert np.all(np.abs(dq) <= LIM["velocity"] + 1e-9)
    assert np.all(np.abs(ddq) <= LIM["acceleration"] + 1e-9)
    # acceleration is continuous (jerk-limited): per-cycle change ≤ jerk·dt
    assert np.all(np.abs(np.diff(ddq, axis=0)) <= LIM["jerk"] / rate + 1e-9)
    # and a move that is not interrupted ends on the goal
    mover.reset(q0)
    mover.move_to(q1)
    while not mover.finished:
        s = mover.update()
    np.testing.assert_allclose(s.q, q1, atol=1e-9)


def test_stop_from_arbitrary_state():
    rng = np.random.default_rng(1)
    for _ in range(5):
        dq = rng.uniform(-1, 1, N) * LIM["velocity"]
        ddq = rng.uniform(-1, 1, N) * LIM["acceleration"]
        traj = stop_trajectory(np.zeros(N), dq, ddq)
        end = traj.sample_full(traj.duration)
        assert np.max(np.abs(end.dq)) < 1e-9 and np.max(np.abs(end.ddq)) < 1e-9
        acc = np.array([traj.sample_full(t).ddq for t in np.linspace(0, traj.duration, 200)])
        assert np.all(np.abs(acc) <= LIM["acceleration"] + 1e-9)


def test_toppra_is_imported_without_pyplot_and_pyplot_still_plots():
    """toppra's module-level ``import matplotlib.pyplot`` is deferred (timing._defer_pyplot):
    pyplot is not loaded by timing a path, and every way of importing it afterwards gets the
    real module (a fresh interpreter: this one may have imported matplotlib already)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "import numpy as np\n"
        "from lfo_bt.motion.timing import time_parameterize\n"
        "from lfo_bt.motion.kinematics import CONTROLLED_JOINTS\n"
        "Q = np.zeros((3, len(CONTROLLED_JOINTS))); Q[1, 0] = 0.2; Q[2, 0] = 0.4\n"
        "time_parameterize(Q)\n"
        "print('deferred', type(sys.modules['matplotlib.pyplot']).__name__ == '_DeferredPyplot')\n"
        "import matplotlib; matplotlib.use('Agg')\n"
        "import matplotlib.pyplot\n"
        "fig = matplotlib.pyplot.figure(); matplotlib.pyplot.close(fig)\n"
        "import toppra.algorithm.algorithm as al\n"
        "from matplotlib import pyplot as p3\n"
        "print('same', al.plt.figure is p3.figure, type(sys.modules['matplotlib.pyplot']).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "deferred True" in out.stdout  # timing a path did not load pyplot
    assert "same True module" in out.stdout  # toppra's plt and ours are the real pyplot now
