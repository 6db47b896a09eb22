"""Speed of ``lfo-bt eval``: the speed-up of 2 Ray workers over 1, and what a trial costs on
the evaluator beyond the run itself.

The same N trials (the example models, scene seeds 1…k each, as ``lfo-bt run --randomize
--seed S`` builds them) are run three ways:

1. *bare*: ``lfo-bt run MODEL --randomize --seed S --display quiet --report R``, one process
   per trial, one after another — what a user does today.  Per trial: the process's wall time,
   and the tree's own execution time from the report (``timing.wall_time``);
2. ``lfo-bt eval`` with ``--workers 1``;
3. ``lfo-bt eval`` with ``--workers 2``.

Figures (``--json``: one JSON object on the last line):

* ``speedup_trials`` — trials phase of workers 1 over workers 2 (Ray and worker start-up
  excluded: the figure that scales); ``speedup_end_to_end`` — the whole command;
* ``overhead_per_trial_s`` — eval's trials phase with 1 worker, per trial, minus the mean
  tree execution time of the *same* trials (``timing.run_wall_s``, the very ``execute`` a bare
  ``lfo-bt run`` times as ``timing.wall_time``): everything the evaluator adds to a run (scene
  reset, tree build, report, transport, judging, rewriting trials.jsonl).  Measured within one
  evaluation, so a machine whose load changes between the runs skews it less;
  ``overhead_vs_bare_s`` is the same against the bare runs' tree time;
* ``bare_process_s`` and ``eval_w1_per_trial_s`` — what a user waits per trial either way
  (the bare process pays imports and the scene build every time; a worker pays them once).

Also checked: every trial has the same outcome in all three.  Timing on a shared machine is
noisy; rerun on a quiet one: ``python benchmarks/bench_eval.py [--trials 20] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"
DEFAULT_MODELS = ["pick-carry-place-cup", "open-fridge", "open-drawer", "wipe-table"]


def bare(model: Path, seed: int, tmp: Path) -> tuple[float, float, str]:
    report = tmp / f"{model.stem}-{seed}.json"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(model), "--randomize", "--seed", str(seed), "--report", str(report),
                    "--display", "quiet"], capture_output=True, env={**os.environ, "MUJOCO_GL": "egl"}, check=False)
    wall = time.perf_counter() - t0
    r = json.loads(report.read_text())
    return wall, r["timing"]["wall_time"], r["outcome"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20, help="trials in all, spread over the models (default 20)")
    ap.add_argument("--models", default=",".join(DEFAULT_MODELS), help="example models (default: the four of the one-shot loop)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    models = [EXAMPLES / f"{m}.json" for m in args.models.split(",") if m]
    missing = [str(m) for m in models if not m.exists()]
    if missing or args.trials < len(models):
        print(f"bad arguments: missing {missing}" if missing else "--trials must be ≥ the number of models", file=sys.stderr)
        return 2
    per = args.trials // len(models)
    seeds = list(range(1, per + 1))
    n = per * len(models)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lfo_bt.eval import EvalConfig, evaluate

    with tempfile.TemporaryDirectory() as tmp:
        tmp_p = Path(tmp)
        bare_runs = {(m.stem, s): bare(m, s, tmp_p) for m in models for s in seeds}
        evals = {}
        for k in (1, 2):
            t0 = time.perf_counter()
            res = evaluate(EvalConfig(models=[str(m) for m in models], trials=per, scene_seeds=seeds, workers=k, out=str(tmp_p / f"w{k}")), quiet=True)
            evals[k] = (time.perf_counter() - t0, res)
    proc = [w for w, _, _ in bare_runs.values()]
    tree = [t for _, t, _ in bare_runs.values()]
    (w1_wall, r1), (w2_wall, r2) = evals[1], evals[2]
    run1, run2 = r1.summary["engine"]["run_s"], r2.summary["engine"]["run_s"]
    same = all(
        {(r["group"], r["scene_seed"]): r["run_outcome"] for r in res.records} == {k: v[2] for k, v in bare_runs.items()}
        for res in (r1, r2)
    )
    fig = {
        "trials": n,
        "bare_process_s": statistics.mean(proc),
        "bare_tree_s": statistics.mean(tree),
        "eval_w1_per_trial_s": w1_wall / n,
        "eval_w1_trials_phase_s": run1,
        "eval_w2_trials_phase_s": run2,
        "eval_w1_start_s": r1.summary["engine"]["start_s"],
        "eval_w2_start_s": r2.summary["engine"]["start_s"],
        "speedup_trials": run1 / run2,
        "speedup_end_to_end": w1_wall / w2_wall,
        "overhead_per_trial_s": run1 / n - statistics.mean(r["timing"]["run_wall_s"] for r in r1.records),
        "overhead_vs_bare_s": run1 / n - statistics.mean(tree),
        "outcomes_agree": same,
    }
    print(f"{n} trials ({len(models)} models × seeds 1..{per}); load average {os.getloadavg()[0]:.1f} — figures on a shared machine are noisy")
    print(f"{'':<34}{'wall s':>10}{'per trial s':>13}")
    print(f"{'bare lfo-bt run (process)':<34}{sum(proc):>10.1f}{statistics.mean(proc):>13.2f}")
    print(f"{'bare lfo-bt run (tree only)':<34}{sum(tree):>10.1f}{statistics.mean(tree):>13.2f}")
    for k, (wall, res) in evals.items():
        e = res.summary["engine"]
        print(f"{f'eval --workers {k} (whole command)':<34}{wall:>10.1f}{wall / n:>13.2f}")
        print(f"{f'eval --workers {k} (trials phase)':<34}{e['run_s']:>10.1f}{e['run_s'] / n:>13.2f}   (start {e['start_s']:.1f} s)")
    print(f"speed-up of 2 workers over 1: {fig['speedup_trials']:.2f}× (trials phase), {fig['speedup_end_to_end']:.2f}× (whole command)")
    print(f"overhead per trial over the tree's own execution: {fig['overhead_per_trial_s']:+.3f} s "
          f"(against the bare runs' tree time: {fig['overhead_vs_bare_s']:+.3f} s)")
    print(f"outcomes agree (bare, 1 worker, 2 workers): {same}")
    if args.json:
        print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in fig.items()}))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
