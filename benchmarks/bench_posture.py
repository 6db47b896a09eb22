"""Posture benchmark: does the robot take the demonstrating person's posture?

One-shot models only, because only they carry a person's posture: for each operation and each
synth seed, ``lfo-bt synth OP --seed S`` → ``encode`` → run in MuJoCo with ``--randomize
--seed S+1``, once with the demonstrated posture as an IK target (``--posture-weight 0.1``, the
default) and once without (``0``).  Every run's ``report.posture`` (see
``lfo_bt/decoder/posture_watch.py``) gives, per task, the manipulating arm's whole-task
agreement of the digitized upper-arm and forearm codes with the demonstrated ones at the
proportionally mapped demonstration time, and the median angle between them.

Printed: one table row per (task type, posture weight): runs, mean agreement and median angle
of upper arm and forearm, share of runs where the planner was given the posture, and the
success rate of the runs.  The last line is one JSON object (``--json`` prints only that).

    python benchmarks/bench_posture.py --seeds 1000-1019
    python benchmarks/bench_posture.py --ops pick-carry-place-cup --seeds 1000-1002 --weights 0.1
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from lfo_bt.decoder import execute  # noqa: E402
from lfo_bt.encoder.pipeline import encode_demonstration  # noqa: E402
from lfo_bt.encoder.recording import read_recording  # noqa: E402
from lfo_bt.errors import BadInput  # noqa: E402
from lfo_bt.plugins import get_registry  # noqa: E402
from lfo_bt.scene import load_environment  # noqa: E402
from lfo_bt.synth import OPERATIONS, synthesize  # noqa: E402

DEFAULT_OPS = ("pick-carry-place-cup", "open-fridge", "open-drawer", "wipe-table")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b) + 1)) if b else [int(a)]
    return out


def one_run(op: str, seed: int, weight: float, env, tmp: Path) -> dict:
    """synth → encode → run; returns the report's posture section, outcome and reason."""
    syn = synthesize(op, env, seed=seed)
    demo_path = tmp / f"{op}-{seed}.json"
    demo_path.write_text(json.dumps(syn.recording))
    try:
        enc = encode_demonstration(read_recording(demo_path, env), env)
    except BadInput as exc:
        return {"outcome": "encode-failed", "reason": str(exc), "posture": {}}
    backend = get_registry().backend("mujoco")(env.scene, seed=seed + 1, randomize=True)
    try:
        ex = execute(enc.document, backend, display="quiet", posture_weight=weight)
    finally:
        backend.close()
    return {"outcome": ex.result.outcome, "reason": ex.result.reason, "posture": ex.report["posture"]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ops", nargs="+", default=list(DEFAULT_OPS), choices=list(OPERATIONS))
    ap.add_argument("--seeds", default="1000-1004", help="synth seeds, e.g. 1000-1019 or 1,5,9")
    ap.add_argument("--weights", nargs="+", type=float, default=[0.1, 0.0], help="posture weights to compare")
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    args = ap.parse_args(argv)
    env = load_environment("kitchen")
    rows: dict[tuple[str, float], dict[str, list]] = defaultdict(lambda: defaultdict(list))
    runs: dict[float, list[bool]] = defaultdict(list)
    with tempfile.TemporaryDirectory() as d:
        for op in args.ops:
            for seed in _seeds(args.seeds):
                for w in args.weights:
                    r = one_run(op, seed, w, env, Path(d))
                    runs[w].append(r["outcome"] == "success")
                    if not args.json:
                        print(f"{op} seed {seed} weight {w}: {r['outcome']} {r['reason'][:100]}", file=sys.stderr)
                    for label, p in r["posture"].items():
                        ttype = label.split(" ")[0]
                        cell = rows[(ttype, w)]
                        cell["targeted"].append(p["posture_targeted"])
                        cell["success"].append(r["outcome"] == "success")
                        for seg in ("upper_arm", "forearm"):
                            if p[seg] is not None:
                                cell[f"{seg}_agree"].append(p[seg]["agreement"])
                                cell[f"{seg}_angle"].append(p[seg]["median_angle_deg"])
    table = []
    for (ttype, w), cell in sorted(rows.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        def m(key: str, f=statistics.fmean):
            return round(f(cell[key]), 3) if cell[key] else None
        table.append({"task": ttype, "weight": w, "runs": len(cell["success"]),
                      "upper_arm_agreement": m("upper_arm_agree"), "upper_arm_median_deg": m("upper_arm_angle", statistics.median),
                      "forearm_agreement": m("forearm_agree"), "forearm_median_deg": m("forearm_angle", statistics.median),
                      "targeted": m("targeted"), "success": m("success")})
    summary = {"seeds": args.seeds, "ops": args.ops, "table": table,
               "success_by_weight": {str(w): f"{sum(v)}/{len(v)}" for w, v in runs.items()}}
    if not args.json:
        print(f"{'task':<8} {'weight':>6} {'runs':>4} {'upper agree':>11} {'upper med°':>10} {'fore agree':>10} {'fore med°':>9} {'targeted':>8} {'success':>7}")
        for r in table:
            print(f"{r['task']:<8} {r['weight']:>6} {r['runs']:>4} {r['upper_arm_agreement']!s:>11} {r['upper_arm_median_deg']!s:>10} "
                  f"{r['forearm_agreement']!s:>10} {r['forearm_median_deg']!s:>9} {r['targeted']!s:>8} {r['success']!s:>7}")
        print("runs succeeded:", summary["success_by_weight"])
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
