"""Speed and quality figures of lfo_bt.motion (IK, toppra, ruckig, model cold start, mimicry).

Run:  python benchmarks/bench_motion.py [--json] [--quick]

Prints a table (median / p95 / p99 after warm-up); with ``--json`` the last line of stdout
is one JSON object of named figures, for comparison between commits.  Canonical scenes:
the pelvis at the kitchen mount (0, 0, 0.793), IK targets from FK of seeded random
configurations, the cup grasp point as tool offset.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time

import numpy as np

COLD_START = r"""
import time
t0 = time.perf_counter()
from lfo_bt.motion.kinematics import load_kinematics
kin = load_kinematics()
kin.T_world_frame("right_hand_palm_link")
print(time.perf_counter() - t0)
"""


def stats(xs: list[float]) -> dict[str, float]:
    a = np.asarray(xs)
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "p99": float(np.percentile(a, 99)), "n": len(xs)}


def timed(fn, n: int, warmup: int) -> list[float]:
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def bench_cold_start(runs: int) -> list[float]:
    """Fresh interpreter each run: import + slim URDF (cached on disk after the first) + placo load."""
    out = []
    for _ in range(runs + 1):
        r = subprocess.run([sys.executable, "-c", COLD_START], capture_output=True, text=True, check=True)
        out.append(float(r.stdout.strip().splitlines()[-1]))
    return out[1:]  # the first run may write the disk cache


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="last line of stdout: one JSON object")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    reps = 20 if args.quick else 60

    from lfo_bt.errors import PlanningError
    from lfo_bt.motion.evaluation import evaluate_mimicry, sample_demonstrations
    from lfo_bt.motion.ik import GRASP_POINT_CUP, HandTarget, PostureTarget, solve_ik
    from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, load_kinematics, pose_matrix
    from lfo_bt.motion.online import OnlineMover, stop_trajectory
    from lfo_bt.motion.timing import time_parameterize

    rows: dict[str, dict[str, float]] = {}
    figures: dict[str, float] = {}

    # model cold start (fresh subprocess)
    rows["kinematics cold start [s]"] = stats(bench_cold_start(3 if args.quick else 5))
    t = time.perf_counter()
    kin = load_kinematics()
    rows["kinematics load, warm process [s]"] = stats(timed(load_kinematics, 10, 2))
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    del t

    # IK per call, from the zero pose (cold solve) and warm-started along a path
    demos = sample_demonstrations(kin, reps, seed=5, p_palm_tool=GRASP_POINT_CUP)
    zero = np.zeros(len(CONTROLLED_JOINTS))
    it = iter(demos * 10)

    failures = {"hand only": 0, "hand + posture": 0}

    def ik_hand_only():
        d = next(it)
        try:
            solve_ik(kin, [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)], q_start=zero)
        except PlanningError:
            failures["hand only"] += 1

    def ik_with_posture():
        d = next(it)
        try:
            solve_ik(
                kin,
                [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)],
                [PostureTarget(d.side, d.upper_arm, d.forearm)],
                q_start=zero,
            )
        except PlanningError:
            failures["hand + posture"] += 1

    rows["IK solve, hand only, from zero pose [s]"] = stats(timed(ik_hand_only, reps, 3))
    rows["IK solve, hand + posture, from zero pose [s]"] = stats(timed(ik_with_posture, reps, 3))
    figures["IK failures, hand only (of timed)"] = failures["hand only"]
    figures["IK failures, hand + posture (of timed)"] = failures["hand + posture"]

    ys = np.linspace(-0.28, -0.08, 101)
    path_targets = [HandTarget.from_pose("right", pose_matrix([0.30, y, 0.86]), GRASP_POINT_CUP["right"]) for y in ys]
    pst = [PostureTarget("right", "place-low", "forward-middle")]
    solve_ik(kin, [path_targets[0]], pst, q_start=zero)
    k = iter(path_targets[1:] * 10)
    rows["IK solve, warm-started along a 2 mm-step path [s]"] = stats(timed(lambda: solve_ik(kin, [next(k)], pst), reps, 3))

    # whole-body IK on the mobile mount: base + waist + arm in one problem, per waypoint
    # along a path (the base heavily weighted), and along a door arc where it must step
    from lfo_bt.motion.ik import WholeBodyIK as _WB
    from lfo_bt.motion.primitives import arc_poses, path_ik_options

    kin_m = load_kinematics(mount="mobile")
    kin_m.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    # a door arc: the hand on a bar 0.36 m from a hinge in front-right, swept 90°
    from lfo_bt.motion.ik import GRASP_POINT_BAR, WARM_START_WITHIN_M, WARM_START_WITHIN_RAD

    hinge = np.array([0.50, -0.09, 1.13])
    T0 = pose_matrix([0.40, -0.44, 1.13], [0.7071, 0.0, 0.0, -0.7071])
    arc = arc_poses(T0, hinge, [0.0, 0.0, -1.0], math.radians(90), step=0.01)[1:]
    # the default path options, and with the warm start (docs/speed.md; off by default)
    variants = {"": path_ik_options(move_base=True),
                ", warm start": path_ik_options(move_base=True, warm_start_within_m=WARM_START_WITHIN_M, warm_start_within_rad=WARM_START_WITHIN_RAD)}
    for tag, opts in variants.items():
        wb = _WB(kinematics=kin_m, options=opts)
        per_wp: list[float] = []
        per_wp_cpu: list[float] = []
        steps: list[int] = []
        for rep in range(2 if args.quick else 5):
            wb.set_q(zero)
            kin_m.set_base_q([0.0, 0.0, 0.0])
            t0, c0 = time.perf_counter(), time.process_time()
            wb.solve_path([[t] for t in path_targets[:100]], pst)
            per_wp.append((time.perf_counter() - t0) / 100)
            per_wp_cpu.append((time.process_time() - c0) / 100)
            steps += wb.path_qp_steps
        rows[f"whole-body IK (base+waist+arm) per waypoint, 2 mm path{tag} [s]"] = stats(per_wp)
        rows[f"  2 mm path{tag}, CPU time of this process, per waypoint [s]"] = stats(per_wp_cpu)
        figures[f"  QP steps per waypoint, 2 mm path{tag} (mean)"] = float(np.mean(steps))
        arc_wp: list[float] = []
        arc_wp_cpu: list[float] = []
        arc_steps: list[int] = []
        reached: list[int] = []
        for rep in range(2 if args.quick else 4):
            wb.set_q(zero)
            kin_m.set_base_q([0.0, 0.0, 0.0])
            t0, c0 = time.perf_counter(), time.process_time()
            Qa, stop = wb.solve_path_prefix([[HandTarget.from_pose("right", T, GRASP_POINT_BAR["right"])] for T in arc], max_joint_step=0.35)
            arc_wp.append((time.perf_counter() - t0) / max(1, len(Qa)))
            arc_wp_cpu.append((time.process_time() - c0) / max(1, len(Qa)))
            arc_steps += wb.path_qp_steps
            reached.append(len(Qa))
        rows[f"whole-body IK per waypoint, 90° door arc{tag} [s]"] = stats(arc_wp)
        rows[f"  door arc{tag}, CPU time of this process, per waypoint [s]"] = stats(arc_wp_cpu)
        figures[f"  QP steps per waypoint, door arc{tag} (mean)"] = float(np.mean(arc_steps))
        figures[f"door arc{tag}: waypoints reached (of {len(arc)})"] = min(reached)

    # toppra on a 100-waypoint IK path
    from lfo_bt.motion.ik import WholeBodyIK

    ik = WholeBodyIK(kinematics=kin)
    ik.set_q(zero)
    Q = ik.solve_path([[t] for t in path_targets[:100]], pst)
    rows["toppra, 100-waypoint IK path [s]"] = stats(timed(lambda: time_parameterize(Q), max(10, reps // 3), 2))
    traj = time_parameterize(Q)
    figures["toppra path duration [s]"] = traj.duration

    # ruckig per control cycle (move then stop), and a whole stop plan
    mover = OnlineMover(rate_hz=500.0)
    q1 = zero.copy()
    q1[CONTROLLED_JOINTS.index("right_elbow_joint")] = 1.0
    q1[CONTROLLED_JOINTS.index("left_shoulder_pitch_joint")] = -0.8
    cycle: list[float] = []
    for rep in range(3 if args.quick else 6):
        mover.reset(zero)
        mover.move_to(q1)
        n = 0
        while not mover.finished:
            t0 = time.perf_counter()
            mover.update()
            cycle.append(time.perf_counter() - t0)
            n += 1
            if n == 150 and rep % 2:
                mover.stop()
    rows["ruckig OnlineMover.update per cycle (17 DOF) [s]"] = stats(cycle[20:])
    rng = np.random.default_rng(0)
    from lfo_bt.motion.kinematics import limits_arrays

    v = limits_arrays()["velocity"]
    rows["ruckig stop plan from random state [s]"] = stats(
        timed(lambda: stop_trajectory(zero, rng.uniform(-1, 1, len(zero)) * v), reps, 5)
    )

    # posture mimicry agreement
    mim_demos = sample_demonstrations(kin, 40 if args.quick else 100, seed=21, p_palm_tool=GRASP_POINT_CUP)
    rep = evaluate_mimicry(kin, mim_demos)
    figures["posture mimicry agreement [%]"] = 100.0 * rep.agreement
    figures["posture mimicry cases"] = rep.n
    figures["mimicry max hand error [mm]"] = 1000.0 * rep.max_position_error
    figures["mimicry IK failures"] = rep.failed

    # table
    print(f"{'figure':62s} {'median':>10s} {'p95':>10s} {'p99':>10s} {'n':>5s}")
    for name, s in rows.items():
        unit_ms = name.endswith("[s]") and s["median"] < 0.5
        f = 1e3 if unit_ms else 1.0
        label = name.replace("[s]", "[ms]") if unit_ms else name
        print(f"{label:62s} {s['median'] * f:10.3f} {s['p95'] * f:10.3f} {s['p99'] * f:10.3f} {s['n']:5d}")
    for name, val in figures.items():
        print(f"{name:62s} {val:10.2f}")
    if args.json:
        out = {}
        for name, s in rows.items():
            key = name.split(" [")[0]
            out[key + " median [s]"] = s["median"]
            out[key + " p95 [s]"] = s["p95"]
        out.update(figures)
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
