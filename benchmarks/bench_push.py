"""Open-hand push of the cup by 10 cm in the kitchen (plugins/lfo_bt_push): success over seeds.

Each seed resets the kitchen randomized (furniture offsets, the cup ±2 cm, any yaw) and runs
``plugins/lfo_bt_push/examples/push-cup.json`` (right palm, 10 cm to the left) through
``lfo_bt.decoder.execute`` with the push plugin registered.  A run is judged from the world
state after it, not from the tree's outcome alone: the cup's final position within 2 cm
(in the table plane) of where it started plus 10 cm along the push direction, tilt < 15°, no
hand touching it.  Also printed: the tree's outcome, the cup's travel and lateral drift,
what the back-off moved it, and wall time (noisy on a shared machine).

Usage: ``python benchmarks/bench_push.py [SEED ...]`` (default seeds 1…20); ``--json`` ends
the output with one JSON object.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PUSH = ROOT / "plugins" / "lfo_bt_push"
TOLERANCE_M = 0.02
UPRIGHT_DEG = 15.0


def registry():
    """The installed plugins plus lfo_bt_push, whether or not it was pip-installed."""
    from lfo_bt.plugins import get_registry, make_plugin_manager

    reg = get_registry()
    if "push" in reg.tasks:
        return reg
    sys.path.insert(0, str(PUSH))
    return make_plugin_manager(extra=[importlib.import_module("lfo_bt_push").plugin])


def run_seed(seed: int, reg, doc) -> dict:
    from lfo_bt.decoder import execute

    task = doc.operations[0].tasks[0].skill
    t0 = time.perf_counter()
    backend = reg.backend("mujoco")("kitchen", seed=seed, randomize=True)
    start = np.asarray(backend.world().objects[task.object].position, float)
    ex = execute(doc, backend, display="quiet", registry=reg)
    wall = time.perf_counter() - t0
    cup = ex.report["world"]["objects"][task.object]
    end = np.asarray(cup["position"], float)
    d = np.asarray(task.direction, float)
    target = start + task.distance * d
    err = float(np.linalg.norm((end - target)[:2]))
    lateral = float(np.linalg.norm(((end - start) - ((end - start) @ d) * d)[:2]))
    touched = any(task.object in h["contacts"] for h in ex.report["world"]["hands"].values())
    ok = err <= TOLERANCE_M and cup["tilt_deg"] < UPRIGHT_DEG and not touched
    notes = ex.report.get("notes", {}).get("push", {})
    return {"seed": seed, "ok": ok, "outcome": ex.result.outcome, "reason": ex.result.reason,
            "moved_m": float((end - start) @ d), "error_m": err, "lateral_m": lateral, "tilt_deg": cup["tilt_deg"],
            "back_off_m": notes.get("retreat_displacement_m", math.nan), "wall_s": wall}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("seeds", nargs="*", type=int, help="seeds (default 1…20)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    seeds = args.seeds or list(range(1, 21))
    from lfo_bt.model.taskmodel import load_task_model

    reg = registry()
    doc = load_task_model(PUSH / "examples" / "push-cup.json", reg)
    rows = []
    print(f"{'seed':>4} {'ok':>3} {'tree':>8} {'moved cm':>8} {'err cm':>6} {'drift cm':>8} {'tilt°':>5} {'back-off mm':>11} {'wall s':>6}  reason")
    for s in seeds:
        r = run_seed(s, reg, doc)
        rows.append(r)
        print(f"{s:>4} {'yes' if r['ok'] else 'NO':>3} {r['outcome']:>8} {r['moved_m'] * 100:8.1f} {r['error_m'] * 100:6.1f} "
              f"{r['lateral_m'] * 100:8.1f} {r['tilt_deg']:5.1f} {r['back_off_m'] * 1000:11.1f} {r['wall_s']:6.1f}  {r['reason']}", flush=True)
    n_ok = sum(r["ok"] for r in rows)
    errs = [r["error_m"] for r in rows]
    print(f"\npush cup 10 cm: {n_ok}/{len(rows)} within {TOLERANCE_M * 100:.0f} cm of target, upright, released "
          f"(tree success {sum(r['outcome'] == 'success' for r in rows)}/{len(rows)}); "
          f"error median {np.median(errs) * 100:.1f} cm, max {max(errs) * 100:.1f} cm")
    if args.json:
        print(json.dumps({"seeds": seeds, "ok": n_ok, "n": len(rows), "rows": rows}))
    return 0 if n_ok == len(rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
