"""Where the robot grasps a cup well: the cup example with the cup on a grid of places.

The robot stands on its fixed stand (no stance step: the grasp is judged from where it
stands), the kitchen nominal, and the cup is placed at each (x, y) of the grid [m, world; the
pelvis is at (0, 0)].  Each run is the whole example (grasp, lift, carry, place, release),
judged from the reported world state: the cup on the shelf-top, upright, released.  The table
shows ✓ or the failing node, so one sees where the grasp itself fails (the cup knocked over,
not pinched, the lift slipping) and where the carry or the shelf does.
``lfo_bt.decoder.stance.GRASP_ZONE`` (where a walking robot brings a free object before it
grasps) is read off this table.

    python benchmarks/bench_grasp_zone.py [--x 0.22 0.30 0.38] [--y -0.02 0.04 0.10 0.16] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "task_library" / "examples" / "pick-carry-place-cup.json"


def run_at(x: float, y: float, tmp: Path) -> dict:
    """The cup example with the cup at (x, y): outcome, the failing node's reason, the final cup."""
    scene = tmp / f"cup_{x:+.3f}_{y:+.3f}.py"
    scene.write_text(f"from scenes.kitchen import KitchenScene\nscene = KitchenScene(cup_xy=({x!r}, {y!r}))\n")
    report = tmp / f"r_{x:+.3f}_{y:+.3f}.json"
    subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(MODEL), "--scene", str(scene), "--mount", "fixed", "--max-time", "60",
                    "--display", "quiet", "--report", str(report)], capture_output=True, text=True, timeout=900, env={**os.environ, "MUJOCO_GL": "egl"})
    if not report.exists():
        return {"x": x, "y": y, "ok": False, "why": "no report"}
    r = json.loads(report.read_text())
    w = r["world"]
    cup, area = w["objects"]["cup"], w["areas"]["shelf-top"]
    from lfo_bt.model.environment import Area

    inside = Area(name="shelf-top", center=area["center"], size=area["size"], yaw=area.get("yaw", 0.0)).contains(cup["position"])
    released = not any("cup" in h["contacts"] for h in w["hands"].values())
    ok = r["outcome"] == "success" and inside and cup["tilt_deg"] < 15 and released
    return {"x": x, "y": y, "ok": ok, "why": "" if ok else (r.get("reason") or "cup not placed")[:60]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--x", type=float, nargs="+", default=[0.22, 0.30, 0.38], help="cup x [m, world] (ahead of the pelvis)")
    ap.add_argument("--y", type=float, nargs="+", default=[-0.02, 0.04, 0.10, 0.16], help="cup y [m, world] (left of the pelvis)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    with tempfile.TemporaryDirectory() as tmp:
        rows = [run_at(x, y, Path(tmp)) for x in args.x for y in args.y]
    print("cup example, fixed stand, nominal kitchen, cup at (x, y) [m] (pelvis at 0, 0; left shoulder at y ≈ +0.15)")
    corner = "x \\ y"
    print(f"{corner:>8}" + "".join(f"{y:>+10.2f}" for y in args.y))
    for x in args.x:
        cells = [next(r for r in rows if r["x"] == x and r["y"] == y) for y in args.y]
        print(f"{x:>8.2f}" + "".join(f"{'✓' if c['ok'] else '✗':>10}" for c in cells))
    for r in rows:
        if not r["ok"]:
            print(f"  ({r['x']:.2f}, {r['y']:+.2f}): {r['why']}")
    if args.json:
        print(json.dumps({"cells": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
