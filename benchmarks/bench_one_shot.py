"""One shot, as issue 13 specifies it: ``lfo-bt synth OP --seed S`` → ``encode`` → ``run
--randomize --seed S+1``, for synth seeds S in a range, per operation — through ``lfo-bt eval
--one-shot OP --demo-seeds A-B`` (the evaluator's Ray workers; each trial judged from the
reported world state by the criterion the encoded model implies, :mod:`lfo_bt.eval.criteria`).

Prints, per operation: demonstrations, encoded, successes and rate; the failures by reason
(failing node and message with the numbers taken out, :func:`lfo_bt.eval.stats.failure_key`);
and for ``open-fridge`` how far the person opened the door (the synthetic person's whole swing)
against the angle it ended at, with the count the issue asks for: of the runs whose demonstration opened
the door ≥ 90°, how many ended ≥ 85° (target: ≥ 95 %).

Usage: ``python benchmarks/bench_one_shot.py [--seeds 1000-1099] [--ops open-fridge,...]
[--trials 1] [--mount mobile|fixed] [--variation kitchen|stand] [--jobs 2] [--out DIR]
[--json]``.  Defaults: the four operations, seeds 1000-1099, the walking robot in the
kitchen's variation.  ``--out`` keeps the evaluation (and resumes it when rerun).
About 30-60 s of CPU per trial: 400 trials take a few hours on 2 cores.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import sys
import tempfile
from pathlib import Path

OPS = ("open-fridge", "pick-carry-place-cup", "open-drawer", "wipe-table")


def shown_door_deg(seed: int, env) -> float | None:
    """How far the synthetic person opened the door [deg]: the whole swing (its ground truth,
    the same demonstration the evaluator encoded), not only the encoded RV-RV share."""
    from lfo_bt.eval.core import synthesize

    travel = synthesize("open-fridge", env, seed=seed).truth.get("articulation_travel")
    return None if travel is None else math.degrees(abs(travel))


def door_deg(record: dict) -> float | None:
    for name, a in record.get("world", {}).get("articulations", {}).items():
        if a.get("kind") == "revolute":
            return math.degrees(abs(float(a["value"])))
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000-1099", help="synth seeds, e.g. 1000-1099 or 1000,1004 (default 1000-1099)")
    ap.add_argument("--ops", default=",".join(OPS), help=f"comma-separated operations (default {','.join(OPS)})")
    ap.add_argument("--trials", type=int, default=1, help="scenes per demonstration: S+1 … S+M (default 1)")
    ap.add_argument("--mount", choices=["mobile", "fixed"], default="mobile")
    ap.add_argument("--variation", choices=["kitchen", "stand"], default="kitchen")
    ap.add_argument("--jobs", type=int, default=2, help="Ray workers (default 2)")
    ap.add_argument("--out", default=None, help="keep the evaluation here (rerun to resume)")
    ap.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = ap.parse_args(argv)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lfo_bt.errors import BadInput
    from lfo_bt.eval import EvalConfig, evaluate
    from lfo_bt.eval.specs import parse_seed_list
    from lfo_bt.eval.stats import failure_key

    try:
        seeds = parse_seed_list(args.seeds)
    except ValueError as exc:
        print(f"error: --seeds: {exc}", file=sys.stderr)
        return 2
    ops = [o for o in args.ops.split(",") if o]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or Path(tmp) / "eval")
        cfg = EvalConfig(operations=ops, demo_seeds=seeds, trials=args.trials, workers=args.jobs,
                         backend_options={"mount": args.mount, "variation": args.variation}, out=str(out),
                         resume=bool(args.out) and (out / "run.json").exists())
        try:
            res = evaluate(cfg, quiet=True)
        except BadInput as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2

    figures: dict[str, float] = {}
    print(f"one shot: synth seeds {args.seeds} → encode → run on scene S+1…S+{args.trials}; mount {args.mount}, variation {args.variation}")
    print(f"{'operation':<22}{'trials':>7}{'success':>9}{'rate':>7}")
    for op in ops:
        runs = [r for r in res.records if r["group"] == op]
        ok = sum(r["outcome"] == "success" for r in runs)
        figures[f"{op}_success"] = ok
        figures[f"{op}_trials"] = len(runs)
        print(f"{op:<22}{len(runs):>7}{ok:>9}{(ok / len(runs) if runs else 0):>7.0%}")
    for op in ops:
        bad = [r for r in res.records if r["group"] == op and r["outcome"] != "success"]
        if not bad:
            continue
        print(f"\n{op}: failures by reason")
        by = collections.defaultdict(list)
        for r in bad:
            by[failure_key(r)].append(r.get("demo_seed"))
        for key, who in sorted(by.items(), key=lambda kv: -len(kv[1])):
            print(f"  {len(who):>3} × {key[0]}: {key[1][:140]}  (synth seeds {', '.join(map(str, who))})")
    fridge = [r for r in res.records if r["group"] == "open-fridge"]
    if fridge:
        print("\nopen-fridge: demonstrated sweep → door at the end")
        print(f"{'synth seed':>10}{'scene':>7}{'shown °':>9}{'door °':>8}  outcome")
        wide = wide_ok = 0
        from lfo_bt.eval.core import load_environment

        env = load_environment("kitchen")  # the nominal layout the demonstrations were made in
        shown_by_seed = {s: shown_door_deg(s, env) for s in {r["demo_seed"] for r in fridge}}
        for r in sorted(fridge, key=lambda r: (r.get("demo_seed") or 0, r["trial"])):
            shown, end = shown_by_seed[r["demo_seed"]], door_deg(r)
            if shown is not None and shown >= 90.0:
                wide += 1
                wide_ok += end is not None and end >= 85.0
            print(f"{r.get('demo_seed', ''):>10}{r['scene_seed']:>7}{shown if shown is not None else float('nan'):>9.1f}"
                  f"{end if end is not None else float('nan'):>8.1f}  {r['outcome']}{'' if r['outcome'] == 'success' else ': ' + r['reason'][:90]}")
        print(f"demonstrations ≥ 90°: {wide} runs, {wide_ok} ended ≥ 85° ({(wide_ok / wide if wide else 0):.0%}; target ≥ 95 %)")
        figures["fridge_wide_runs"], figures["fridge_wide_ge_85"] = wide, wide_ok
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
