"""Do two versions of the IK plan the same joint paths?  Solve a fixed set of IK cases, save
the joint trajectories, and compare them with a saved reference.

Why: a speed change to lfo_bt.motion.ik must say whether it changes what the robot does.
Run the same script against the old code (a git worktree of the old commit on PYTHONPATH)
with ``--save``, then against the new code with ``--compare``:

    PYTHONPATH=/path/to/old-worktree python benchmarks/check_ik_paths.py --save /tmp/ik_ref.npz
    PYTHONPATH=$PWD python benchmarks/check_ik_paths.py --compare /tmp/ik_ref.npz

Cases (only public API, so the script runs against older commits too):

* fixed stand, single solves from the zero pose, hand + demonstrated posture (posture seed
  phase and restarts on), right and left arm;
* fixed stand, a 2 mm-step path with a posture that fights the hand (bench_motion's);
* mobile mount, the same path with the base free (bench_motion's whole-body case);
* mobile mount, a 90° door arc, full pose (bench_motion's) and as a bar grasp with its free
  roll and slide;
* mobile mount, a cup carried as a cylinder grasp (yaw free) along a path with per-waypoint
  posture targets that turn (the decoder's posture_path shape), and a base goal;
* both hands at once.

Prints a table: per case, the number of rows, max |Δq| [rad or m] against the reference,
and whether the rows / yielded / misfit waypoints agree.  Exit 1 when any case differs by
more than ``--tol`` (default 1e-9) or a case's outcome (rows reached, stop reason) differs.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np


def cases(steps: dict[str, list[int]] | None = None) -> dict[str, np.ndarray]:
    """The trajectories by case name (``steps``, when given, receives each path's QP steps per waypoint)."""
    from lfo_bt.errors import PlanningError
    from lfo_bt.motion.evaluation import sample_demonstrations
    from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP, HandTarget, PostureTarget, WholeBodyIK, solve_ik
    from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, load_kinematics, pose_matrix
    from lfo_bt.motion.primitives import arc_poses, path_ik_options

    out: dict[str, np.ndarray] = {}
    steps = {} if steps is None else steps
    zero = np.zeros(len(CONTROLLED_JOINTS))

    kin = load_kinematics()
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    demos = sample_demonstrations(kin, 16, seed=5, p_palm_tool=GRASP_POINT_CUP)
    rows, its = [], []
    for d in demos:
        try:
            res = solve_ik(kin, [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)],
                           [PostureTarget(d.side, d.upper_arm, d.forearm)], q_start=zero)
            rows.append(res.q_array)
            its.append(res.iterations)
        except PlanningError:
            rows.append(np.full(len(zero), np.nan))
            its.append(-1)
    out["single solves, hand + posture, from zero"] = np.array(rows)
    out["single solves, hand + posture, from zero: iterations"] = np.array(its, float)

    ys = np.linspace(-0.28, -0.08, 101)
    path = [HandTarget.from_pose("right", pose_matrix([0.30, y, 0.86]), GRASP_POINT_CUP["right"]) for y in ys]
    pst = [PostureTarget("right", "place-low", "forward-middle")]
    ik = WholeBodyIK(kinematics=kin)
    ik.set_q(zero)
    solve_ik(kin, [path[0]], pst, q_start=zero)
    out["fixed, 2 mm path, posture"] = ik.solve_path([[t] for t in path[1:61]], pst)

    kin_m = load_kinematics(mount="mobile")
    kin_m.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    wb = WholeBodyIK(kinematics=kin_m, options=path_ik_options(move_base=True))

    def prefix(name, wps, postures=(), max_joint_step=0.5, **kw):
        wb.set_q(zero)
        kin_m.set_base_q([0.0, 0.0, 0.0])
        Q, stop = wb.solve_path_prefix(wps, postures, max_joint_step=max_joint_step, **kw)
        out[name] = Q
        out[name + ": stop"] = np.array([-1.0 if stop is None else float(stop[0])])
        out[name + ": yielded"] = np.array([float(i) for i, *_ in wb.posture_yielded])
        out[name + ": misfit"] = np.array([float(i) for i, _ in wb.posture_misfit])
        steps[name] = list(getattr(wb, "path_qp_steps", []))  # (not in older commits)

    prefix("mobile, 2 mm path, posture, base free", [[t] for t in path[:60]], pst)
    hinge = np.array([0.50, -0.09, 1.13])
    T0 = pose_matrix([0.40, -0.44, 1.13], [0.7071, 0.0, 0.0, -0.7071])
    arc = arc_poses(T0, hinge, [0.0, 0.0, -1.0], math.radians(90), step=0.01)[1:]
    prefix("mobile, 90° door arc, full pose", [[HandTarget.from_pose("right", T, GRASP_POINT_BAR["right"])] for T in arc], max_joint_step=0.35)
    prefix("mobile, 90° door arc, bar grasp (roll, slide free)",
           [[HandTarget.bar("right", T, GRASP_POINT_BAR["right"], slide_range_m=(-0.03, 0.03))] for T in arc], max_joint_step=0.35)
    # a cup carried: cylinder grasp (yaw free), turning per-waypoint posture, base pulled to a goal
    n = 40
    carry = [[HandTarget.cylinder("right", [0.32 + 0.004 * i, -0.22 + 0.006 * i, 0.88 + 0.002 * i], [0, 0, 1], GRASP_POINT_CUP["right"])] for i in range(n)]
    ups = [(math.cos(a), -0.3, -math.sin(a)) for a in np.linspace(1.2, 0.6, n)]
    per_wp = [[PostureTarget("right", u, "forward-middle", weight=1.0)] for u in ups]
    prefix("mobile, cup carry, cylinder grasp, turning posture, base goal", carry, per_wp, max_joint_step=0.35,
           base_goals=[(0.0, 0.01 * i / n, 0.0) for i in range(n)])
    # both hands
    both = [[HandTarget.from_pose("right", pose_matrix([0.30, -0.20 + 0.003 * i, 0.90]), GRASP_POINT_CUP["right"]),
             HandTarget.from_pose("left", pose_matrix([0.30, 0.20 - 0.003 * i, 0.90]), GRASP_POINT_CUP["left"])] for i in range(30)]
    prefix("mobile, both hands", both)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--save", metavar="NPZ", help="write the trajectories here")
    g.add_argument("--compare", metavar="NPZ", help="compare with a reference written by --save")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest |Δq| that counts as the same [rad or m]")
    args = ap.parse_args()
    steps: dict[str, list[int]] = {}
    out = cases(steps)
    if args.save:
        np.savez(args.save, **out)
        print(f"saved {len(out)} arrays to {args.save}")
        return 0
    ref = dict(np.load(args.compare))
    bad = 0
    print(f"{'case':70s} {'rows':>6s} {'ref':>6s} {'max |dq|':>10s}  same")
    for name in ref:
        a, b = out.get(name), ref[name]
        if a is None:
            print(f"{name:70s} missing")
            bad += 1
            continue
        if a.shape != b.shape:
            print(f"{name:70s} {len(a):6d} {len(b):6d} {'shape':>10s}  NO")
            bad += 1
            continue
        diff = float(np.nanmax(np.abs(a - b))) if a.size else 0.0
        if np.any(np.isnan(a) != np.isnan(b)):
            diff = math.inf
        same = diff <= args.tol
        bad += not same
        print(f"{name:70s} {len(a):6d} {len(b):6d} {diff:10.2e}  {'yes' if same else 'NO'}")
    for name, st in steps.items():
        if st:
            print(f"QP steps per waypoint, {name}: mean {np.mean(st):.2f}, median {np.median(st):.0f}, max {max(st)}")
    print("identical within tolerance" if not bad else f"{bad} case(s) differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
