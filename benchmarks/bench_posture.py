"""Posture benchmark: does the robot take the demonstrating person's posture?

One-shot models only, because only they carry a person's posture: for each operation and each
synth seed, ``lfo-bt synth OP --seed S`` → ``encode`` → run in MuJoCo with ``--randomize
--seed S+1``, once with the demonstrated posture as an IK target (``--posture-weight 0.1``, the
default) and once without (``0``).  Every run's ``report.posture`` (see
``lfo_bt/decoder/posture_watch.py``) gives, per task, the manipulating arm's whole-task
agreement of the digitized upper-arm and forearm codes with the demonstrated ones at the
proportionally mapped demonstration time, and the median angle between them.

Printed: one table row per (task type, posture weight): runs, mean agreement and median angle
of upper arm and forearm, share of runs where the planner was given the posture, share of
runs with waypoints that could not follow it (``infeasible``), the task's median robot time,
and the success rate of the runs; then per (operation, weight) the success and the median
robot time of the whole run.  The last line is one JSON object (``--json`` prints only that).
``--out FILE`` keeps every run's result as JSON lines, ``--table FILE`` prints the tables of
such a file again without running anything.

    python benchmarks/bench_posture.py --seeds 1000-1019
    python benchmarks/bench_posture.py --mount mobile --seeds 1000-1004 --jobs 2 --out mobile.jsonl
    python benchmarks/bench_posture.py --ops pick-carry-place-cup --seeds 1000-1002 --weights 0.1

The figures are deterministic per seed and mount; wall time is the (shared) machine's.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

DEFAULT_OPS = ("pick-carry-place-cup", "open-fridge", "open-drawer", "wipe-table")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b) + 1)) if b else [int(a)]
    return out


def one_run(op: str, seed: int, weight: float, mount: str) -> dict:
    """synth → encode → run; the report's posture section, outcome, reason and robot times."""
    from lfo_bt.decoder import execute
    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.errors import BadInput
    from lfo_bt.plugins import get_registry
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import synthesize

    env = load_environment("kitchen")
    head = {"op": op, "seed": seed, "weight": weight, "mount": mount}
    syn = synthesize(op, env, seed=seed)
    with tempfile.TemporaryDirectory() as d:
        demo_path = Path(d) / f"{op}-{seed}.json"
        demo_path.write_text(json.dumps(syn.recording))
        try:
            enc = encode_demonstration(read_recording(demo_path, env), env)
        except BadInput as exc:
            return {**head, "outcome": "encode-failed", "reason": str(exc), "posture": {}, "sim_time": None, "task_times": {}}
    backend = get_registry().backend("mujoco")(env.scene, seed=seed + 1, randomize=True, mount=mount)
    try:
        ex = execute(enc.document, backend, display="quiet", posture_weight=weight)
    finally:
        backend.close()
    times = {n["name"]: n.get("elapsed") for n in ex.report.get("nodes", []) if n.get("name") in ex.report["posture"]}
    return {**head, "outcome": ex.result.outcome, "reason": ex.result.reason, "posture": ex.report["posture"],
            "sim_time": ex.result.sim_time, "task_times": times, "notes": {k: ex.report.get("notes", {}).get(k) for k in
                                                                         ("posture_dropped", "stances", "retargeted")}}


def _one(args: tuple) -> dict:
    return one_run(*args)


def tables(results: list[dict]) -> dict:
    """Per (task type, weight) and per (operation, weight) figures of a list of run results."""
    rows: dict[tuple[str, float], dict[str, list]] = defaultdict(lambda: defaultdict(list))
    ops: dict[tuple[str, float], dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for r in results:
        w = r["weight"]
        ok = r["outcome"] == "success"
        ops[(r["op"], w)]["success"].append(ok)
        if r.get("sim_time") is not None:
            ops[(r["op"], w)]["sim_time"].append(r["sim_time"])
        for label, p in r["posture"].items():
            cell = rows[(label.split(" ")[0], w)]
            cell["targeted"].append(p["posture_targeted"])
            cell["infeasible"].append(bool(p.get("infeasible")))
            cell["success"].append(ok)
            t = r.get("task_times", {}).get(label)
            if t is not None:
                cell["time"].append(t)
            for seg in ("upper_arm", "forearm"):
                if p[seg] is not None:
                    cell[f"{seg}_agree"].append(p[seg]["agreement"])
                    cell[f"{seg}_angle"].append(p[seg]["median_angle_deg"])

    def m(cell, key: str, f=statistics.fmean):
        return round(f(cell[key]), 3) if cell[key] else None

    table = [{"task": t, "weight": w, "runs": len(c["success"]),
              "upper_arm_agreement": m(c, "upper_arm_agree"), "upper_arm_median_deg": m(c, "upper_arm_angle", statistics.median),
              "forearm_agreement": m(c, "forearm_agree"), "forearm_median_deg": m(c, "forearm_angle", statistics.median),
              "targeted": m(c, "targeted"), "infeasible": m(c, "infeasible"), "robot_s": m(c, "time", statistics.median),
              "success": m(c, "success")}
             for (t, w), c in sorted(rows.items(), key=lambda kv: (kv[0][0], -kv[0][1]))]
    by_op = [{"op": o, "weight": w, "success": f"{sum(c['success'])}/{len(c['success'])}", "robot_s": m(c, "sim_time", statistics.median)}
             for (o, w), c in sorted(ops.items(), key=lambda kv: (kv[0][0], -kv[0][1]))]
    succ: dict[str, list[bool]] = defaultdict(list)
    for r in results:
        succ[str(r["weight"])].append(r["outcome"] == "success")
    return {"table": table, "operations": by_op, "success_by_weight": {w: f"{sum(v)}/{len(v)}" for w, v in succ.items()}}


def print_tables(summary: dict) -> None:
    print(f"{'task':<8} {'weight':>6} {'runs':>4} {'upper agree':>11} {'upper med°':>10} {'fore agree':>10} {'fore med°':>9} "
          f"{'targeted':>8} {'infeas.':>7} {'robot s':>7} {'success':>7}")
    for r in summary["table"]:
        print(f"{r['task']:<8} {r['weight']:>6} {r['runs']:>4} {r['upper_arm_agreement']!s:>11} {r['upper_arm_median_deg']!s:>10} "
              f"{r['forearm_agreement']!s:>10} {r['forearm_median_deg']!s:>9} {r['targeted']!s:>8} {r['infeasible']!s:>7} "
              f"{r['robot_s']!s:>7} {r['success']!s:>7}")
    print(f"{'operation':<22} {'weight':>6} {'success':>7} {'robot s (median)':>16}")
    for r in summary["operations"]:
        print(f"{r['op']:<22} {r['weight']:>6} {r['success']:>7} {r['robot_s']!s:>16}")
    print("runs succeeded:", summary["success_by_weight"])


def main(argv: list[str] | None = None) -> int:
    from lfo_bt.synth import OPERATIONS

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ops", nargs="+", default=list(DEFAULT_OPS), choices=list(OPERATIONS))
    ap.add_argument("--seeds", default="1000-1004", help="synth seeds, e.g. 1000-1019 or 1,5,9")
    ap.add_argument("--weights", nargs="+", type=float, default=[0.1, 0.0], help="posture weights to compare")
    ap.add_argument("--mount", choices=["fixed", "mobile"], default="fixed",
                    help="the robot's mount (default: the fixed stand; `lfo-bt run` defaults to mobile)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--out", default=None, help="write every run's result here as JSON lines")
    ap.add_argument("--table", default=None, metavar="FILE", help="only print the tables of a --out file")
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    args = ap.parse_args(argv)
    if args.table:
        try:
            results = [json.loads(line) for line in Path(args.table).read_text().splitlines() if line.strip()]
        except (OSError, ValueError) as exc:
            print(f"{args.table}: cannot read run results: {exc}", file=sys.stderr)
            return 2
    else:
        if args.jobs < 1:
            print("--jobs must be ≥ 1", file=sys.stderr)
            return 2
        jobs = [(op, s, w, args.mount) for op in args.ops for s in _seeds(args.seeds) for w in args.weights]
        results = []
        out = open(args.out, "w") if args.out else None
        try:
            if args.jobs == 1:
                it = map(_one, jobs)
            else:
                pool = ProcessPoolExecutor(args.jobs)
                it = pool.map(_one, jobs)
            for r in it:
                results.append(r)
                if out:
                    out.write(json.dumps(r) + "\n")
                    out.flush()
                if not args.json:
                    print(f"{r['op']} seed {r['seed']} weight {r['weight']}: {r['outcome']} {r['reason'][:100]} "
                          f"({r['sim_time'] or 0:.1f} s robot time)", file=sys.stderr)
        finally:
            if out:
                out.close()
            if args.jobs > 1:
                pool.shutdown()
    summary = {"seeds": args.seeds, "ops": args.ops, "mount": args.mount, **tables(results)}
    if not args.json:
        print_tables(summary)
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
