"""Success rates and speed of ``lfo-bt run`` on the example task models — through ``lfo-bt eval``.

Each example runs on the scene ``lfo-bt run EXAMPLE --randomize --seed S`` builds, for seeds
1…N, on the evaluator's Ray workers (:mod:`lfo_bt.eval`), and is judged from the *reported
world state*, not from the exit status alone (:mod:`lfo_bt.eval.criteria`, read from each
model; a trial succeeds when the run succeeded *and* the criterion is met):

* pick-carry-place-cup: the cup inside ``shelf-top``, tilt < 15°, no hand touching it;
* open-fridge: door ≥ 60°, or 90 % of a smaller demonstrated sweep (RV-RV's rule);  close-fridge: door ≤ 2° at the end (opened and closed again);
* open-drawer: ≥ 80 % of the travel;  close-drawer: ≤ 6 mm at the end;
* wipe-table: normal force within ±50 % of the model's for ≥ 80 % of the stroke and the
  demonstrated path covered (the PC-PC behaviour's measurements in the report).

Grasp and release displacement, from the same reports (``notes["grasp"]``/``["release"]``,
:func:`lfo_bt.eval.stats.trial_displacement_mm`): how far each trial's grasps and releases
moved what they held [mm, at the handle for a door], median and max over the seeds (issue
12's targets: a release < 5 mm, a grasp of a resting object ≤ 10 mm).

Speed figures, from the same runs: engine overhead per control cycle (tree tick + the
script's IK/ruckig work in that tick), median and p95 [ms]; real-time factor with rendering
off; executed motion duration over toppra's time-optimal duration for the same path and
limits, per planned motion (median and max).

Usage: ``python benchmarks/bench_run.py [--seeds 20] [--jobs 2] [--mount fixed|mobile] [--variation stand|kitchen] [--only cup,fridge] [--perception-noise SIGMA] [--json] [--out DIR]``;
``--perception-noise`` runs every trial with :mod:`lfo_bt.perception`'s tracker error (judged on the true state);
``--jobs`` is the number of Ray workers; with ``--json`` the last line of output is one JSON
object of named figures.  ``--out`` keeps the evaluation's files (trials.jsonl, summary, PNGs).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"

CASES = {
    "cup": "pick-carry-place-cup.json",
    "fridge": "open-fridge.json",
    "drawer": "open-drawer.json",
    "wipe": "wipe-table.json",
    "close-fridge": "close-fridge.json",
    "close-drawer": "close-drawer.json",
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 1..N per example (default 20)")
    ap.add_argument("--jobs", type=int, default=2, help="Ray workers (default 2)")
    ap.add_argument("--only", default=",".join(CASES), help=f"comma-separated subset of {','.join(CASES)}")
    ap.add_argument("--out", default=None, help="keep the evaluation's files here (default: a temporary folder)")
    ap.add_argument("--perception-noise", type=float, default=0.0, metavar="SIGMA",
                    help="behaviours see objects and articulations through a tracker error of SIGMA [m] (docs/perception-noise.md)")
    ap.add_argument("--mount", choices=["mobile", "fixed"], default="fixed",
                    help="the robot's mount (default: the fixed stand, eval's default)")
    ap.add_argument("--variation", choices=["stand", "kitchen"], default=None,
                    help="the scene's variation (default: the mount's, `lfo-bt run --randomize`); kitchen: furniture ±8 cm "
                         "and ±10°, the robot's start ±10 cm and ±15° (a walking robot's: use with --mount mobile)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    names = [n for n in args.only.split(",") if n]
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown case(s) {unknown}; known: {list(CASES)}", file=sys.stderr)
        return 2
    if not (0.0 <= args.perception_noise <= 0.1):
        print("--perception-noise must be within 0..0.1 m", file=sys.stderr)
        return 2
    if args.seeds < 1 or args.jobs < 1:
        print("--seeds and --jobs must be ≥ 1", file=sys.stderr)
        return 2
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lfo_bt.errors import BadInput
    from lfo_bt.eval import EvalConfig, evaluate
    from lfo_bt.eval.stats import trial_displacement_mm

    with tempfile.TemporaryDirectory() as tmp:
        cfg = EvalConfig(models=[str(EXAMPLES / CASES[n]) for n in names], trials=args.seeds, scene_seeds=list(range(1, args.seeds + 1)),
                         workers=args.jobs,
                         backend_options={"mount": args.mount, **({"variation": args.variation} if args.variation else {}),
                                          **({"perception_noise": args.perception_noise} if args.perception_noise > 0 else {})}, out=args.out or str(Path(tmp) / "eval"), resume=bool(args.out) and (Path(args.out) / "run.json").exists())
        try:
            res = evaluate(cfg, quiet=True)
        except BadInput as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    group_of = {Path(CASES[n]).stem: n for n in names}
    figures: dict[str, float] = {}
    ticks: list[float] = []
    ratios: list[float] = []
    rows = []
    for name in names:
        runs = [r for r in res.records if group_of.get(r["group"]) == name]
        ok = exit0 = 0
        sims, walls, rtfs = [], [], []
        moved: dict[str, list[float]] = {"grasp": [], "release": []}
        for r in runs:
            if "robot_s" not in r["timing"]:
                print(f"  {name} seed {r['scene_seed']}: no report ({r['failing_node']}: {r['reason'][:160]})")
                continue
            exit0 += r["run_outcome"] == "success"
            ok += r["outcome"] == "success"
            t = r["timing"]
            sims.append(t["robot_s"])
            walls.append(t["run_wall_s"])
            rtfs.append(t["realtime_factor"])
            ticks.append(t["tick_ms_median"])
            for k in moved:
                x = trial_displacement_mm(r, k)
                if x is not None:
                    moved[k].append(x)
            for m in r.get("planned", []):
                if m["toppra_s"] > 0.2 and m["executed_s"] > 0:
                    ratios.append(m["executed_s"] / m["toppra_s"])
            if r["outcome"] != "success":
                print(f"  {name} seed {r['scene_seed']}: {r['run_outcome']}, {r['judged']}; {r['run_reason'][:160]}")
        n = len(runs)
        rtf = statistics.median(rtfs) if rtfs else 0.0
        rows.append((name, n, exit0, ok, statistics.median(sims) if sims else 0, statistics.median(walls) if walls else 0, rtf,
                     *(f"{statistics.median(v):.1f} / {max(v):.1f}" if v else "-" for v in moved.values())))
        for k, v in moved.items():
            if v:
                figures[f"{name}_{k}_mm_median"], figures[f"{name}_{k}_mm_max"] = statistics.median(v), max(v)
        figures[f"{name}_success_rate"] = ok / n if n else 0.0
        figures[f"{name}_exit0_rate"] = exit0 / n if n else 0.0
        figures[f"{name}_rtf_median"] = rtf
    print()
    print(f"mount {args.mount}, variation {args.variation or 'the mount’s'}, perception noise σ = {args.perception_noise:g} m (lfo_bt.perception; judged on the true state), seeds 1..{args.seeds}")
    print(f"{'example':<14}{'runs':>5}{'exit 0':>8}{'success':>9}{'sim s':>8}{'wall s':>8}{'RTF':>6}{'grasp mm med/max':>19}{'release mm med/max':>21}")
    for name, n, e0, ok, sim, wall, rtf, grasp, release in rows:
        print(f"{name:<14}{n:>5}{e0:>8}{ok:>6}/{n:<2}{sim:>8.1f}{wall:>8.1f}{rtf:>6.1f}{grasp:>19}{release:>21}")
    if ticks:
        figures["tick_ms_median"] = statistics.median(ticks)
        figures["tick_ms_p95_of_run_medians"] = sorted(ticks)[int(0.95 * (len(ticks) - 1))]
    if ratios:
        figures["executed_over_toppra_median"] = statistics.median(ratios)
        figures["executed_over_toppra_max"] = max(ratios)
    print()
    print(f"engine overhead per control cycle (median over runs of the per-run median): {figures.get('tick_ms_median', 0):.3f} ms")
    print(f"executed / toppra duration per motion: median {figures.get('executed_over_toppra_median', 0):.3f}, max {figures.get('executed_over_toppra_max', 0):.3f}")
    if args.json:
        print(json.dumps({k: round(v, 4) for k, v in figures.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
