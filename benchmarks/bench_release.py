"""How far the built-in grasp and release move what they touch, over the examples.

For each example task model (``task_library/examples``) and seed, the kitchen is reset
randomized and the model runs through ``lfo_bt.decoder.execute``; the grasp and release
skills measure their own effect (``lfo_bt.skills.reach_and_grasp`` / ``open_and_retreat``,
reported in ``notes["grasp"]`` and ``notes["release"]``): a free object's position before the
reach vs once gripped, and before opening vs after the retreat and the settling wait; a
door's or drawer's joint value likewise (° for the door, mm for the drawer).

Targets (issue 12): every release < 5 mm (a door's: the handle's arc, angle × handle radius);
a grasp of a resting free object ≤ 10 mm.

Usage: ``python benchmarks/bench_release.py [SEED ...] [--only cup,wipe]`` (default seeds 1…5).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"
NAMES = ["pick-carry-place-cup", "wipe-table", "open-fridge", "close-fridge", "open-drawer", "close-drawer"]
RELEASE_MAX_M = 0.005
GRASP_MAX_M = 0.010


def _mm(note: dict, radius_m: float | None) -> float:
    """A displacement as millimetres at the hand: the note's ``moved_m`` (a door's angle times
    the radius of the grasped point), else a joint angle times the handle area's radius."""
    if "moved_m" in note:
        return note["moved_m"] * 1000.0
    return note["moved"] * (radius_m if note["unit"] == "rad" else 1.0) * 1000.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("seeds", nargs="*", type=int, help="seeds (default 1…5)")
    ap.add_argument("--only", default="", help="comma-separated substrings of example names")
    args = ap.parse_args(argv)
    seeds = args.seeds or [1, 2, 3, 4, 5]
    names = [n for n in NAMES if not args.only or any(o in n for o in args.only.split(","))]

    from lfo_bt.decoder import execute
    from lfo_bt.model.taskmodel import load_task_model
    from lfo_bt.plugins import get_registry

    reg = get_registry()
    print(f"{'example':<22} {'seed':>4} {'outcome':>8} {'grasp moved':>12} {'release moved':>14} {'release mm':>10}  reason  (wall s)")
    summary: dict[str, list[tuple[float, float]]] = {}
    for name in names:
        doc = load_task_model(EXAMPLES / f"{name}.json", reg)
        for seed in seeds:
            t0 = time.perf_counter()
            backend = reg.backend("mujoco")("kitchen", seed=seed, randomize=True)
            ex = execute(doc, backend, display="quiet", registry=reg)
            notes = ex.report.get("notes", {})
            g, r = (notes.get("grasp") or [None])[0], (notes.get("release") or [None])[-1]
            radius = None
            if g is not None and g["unit"] == "rad":
                art = backend.environment.articulation(g["object"])
                h = backend.environment.area(art.handle_area).center
                radius = math.dist(h[:2], art.anchor[:2])

            def show(n):
                if n is None:
                    return "-"
                return f"{math.degrees(n['moved']):.2f}°" if n["unit"] == "rad" else f"{n['moved'] * 1000:.1f} mm"

            rel_mm = _mm(r, radius) if r is not None else math.nan
            summary.setdefault(name, []).append((_mm(g, radius) if g else math.nan, rel_mm))
            print(f"{name:<22} {seed:>4} {ex.result.outcome:>8} {show(g):>12} {show(r):>14} {rel_mm:10.1f}  "
                  f"{ex.result.reason[:70]}  ({time.perf_counter() - t0:.0f} s)", flush=True)
    print()
    print(f"{'example':<22} {'grasp mm median/max':>20} {'release mm median/max':>22} {'release < 5 mm':>15}")
    ok = True
    for name, rows in summary.items():
        gs = [a for a, _ in rows if not math.isnan(a)]
        rs = [b for _, b in rows if not math.isnan(b)]
        good = sum(b < RELEASE_MAX_M * 1000 for b in rs)
        ok &= good == len(rows)
        print(f"{name:<22} {statistics.median(gs):9.1f} / {max(gs):6.1f}  {statistics.median(rs):10.1f} / {max(rs):6.1f}   "
              f"{good:>6}/{len(rows)}" if gs and rs else f"{name:<22} (no measurements)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
