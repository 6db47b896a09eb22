"""Success rates and speed of ``lfo-bt run`` on the example task models.

Each example runs as a user runs it — ``lfo-bt run EXAMPLE --randomize --seed S --report R``
in its own process — for seeds 1…N, and is judged from the *reported world state*, not from
the exit code alone:

* pick-carry-place-cup: the cup inside ``shelf-top``, tilt < 15°, no hand touching it;
* open-fridge: door ≥ 60°;  close-fridge: door ≤ 2° at the end (opened and closed again);
* open-drawer: ≥ 80 % of the travel;  close-drawer: ≤ 6 mm at the end;
* wipe-table: normal force within ±50 % of the model's for ≥ 80 % of the stroke and the
  demonstrated path covered (the PC-PC behaviour's measurements in the report).

Speed figures, from the same reports: engine overhead per control cycle (tree tick + the
script's IK/ruckig work in that tick), median and p95 [ms]; real-time factor with rendering
off; executed motion duration over toppra's time-optimal duration for the same path and
limits, per planned motion (median and max).

Launch time: wall time from spawning ``lfo-bt run`` (the cup example) to the first motion
command the backend receives (a joint target or a base command), median of
``--launch-runs`` fresh processes.

Usage: ``python benchmarks/bench_run.py [--seeds 20] [--jobs 2] [--only cup,fridge] [--mount mobile|fixed] [--launch-runs 3] [--json]``;
with ``--json`` the last line of output is one JSON object of named figures.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"


def _cup(r: dict) -> tuple[bool, str]:
    cup, shelf = r["world"]["objects"]["cup"], r["world"]["areas"]["shelf-top"]
    inside = all(abs(p - c) <= s / 2 for p, c, s in zip(cup["position"], shelf["center"], shelf["size"]))
    released = not any("cup" in h["contacts"] for h in r["world"]["hands"].values())
    ok = inside and cup["tilt_deg"] < 15 and released
    return ok, f"in shelf-top {inside}, tilt {cup['tilt_deg']:.1f}°, released {released}"


def _door(lo: float | None = None, hi: float | None = None):
    def judge(r: dict) -> tuple[bool, str]:
        deg = math.degrees(r["world"]["articulations"]["fridge-door"]["value"])
        ok = (lo is None or deg >= lo) and (hi is None or deg <= hi)
        return ok, f"door {deg:.1f}°"

    return judge


def _drawer(lo: float | None = None, hi_m: float | None = None):
    def judge(r: dict) -> tuple[bool, str]:
        a = r["world"]["articulations"]["drawer"]
        ok = (lo is None or a["fraction_open"] >= lo) and (hi_m is None or a["value"] - a["range"][0] <= hi_m)
        return ok, f"drawer {a['fraction_open'] * 100:.0f} % ({a['value'] * 100:.1f} cm)"

    return judge


def _wipe(r: dict) -> tuple[bool, str]:
    w = r.get("notes", {}).get("wipe")
    if not w:
        return False, "no stroke"
    ok = w["force_in_band"] >= 0.8 and w["coverage"] >= 0.8
    return ok, f"force in band {w['force_in_band']:.0%}, covered {w['coverage']:.0%}"


CASES = {
    "cup": ("pick-carry-place-cup.json", _cup),
    "fridge": ("open-fridge.json", _door(lo=60.0)),
    "drawer": ("open-drawer.json", _drawer(lo=0.8)),
    "wipe": ("wipe-table.json", _wipe),
    "close-fridge": ("close-fridge.json", _door(hi=2.0)),
    "close-drawer": ("close-drawer.json", _drawer(hi_m=0.006)),
}


def run_one(example: Path, seed: int, workdir: Path, mount: str = "mobile") -> dict:
    report = workdir / f"{example.stem}-{seed}.json"
    cmd = [sys.executable, "-m", "lfo_bt", "run", str(example), "--randomize", "--seed", str(seed), "--report", str(report),
           "--display", "quiet", "--mount", mount]
    p = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    r = json.loads(report.read_text()) if report.exists() else None
    return {"seed": seed, "rc": p.returncode, "report": r, "stderr": p.stderr[-400:]}


_PROBE = r"""
import sys, time
import plugins.mujoco_backend as mb
sent = []
def first(orig):
    def wrapped(self, *a, **k):
        if not sent:
            sent.append(time.time())
            print("FIRST_COMMAND", sent[0], flush=True)
        return orig(self, *a, **k)
    return wrapped
mb.MujocoBackend.set_joint_targets = first(mb.MujocoBackend.set_joint_targets)
mb.MujocoBackend.set_base_velocity = first(mb.MujocoBackend.set_base_velocity)
from lfo_bt.cli import main
sys.exit(main(sys.argv[1:]))
"""


def launch_to_first_command(example: Path, mount: str) -> float:
    """Seconds from spawning a fresh ``lfo-bt run`` to its first motion command [s]."""
    import time

    t0 = time.time()
    p = subprocess.run([sys.executable, "-c", _PROBE, "run", str(example), "--display", "quiet", "--mount", mount, "--max-time", "3"],
                       capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"}, cwd=ROOT)
    for line in p.stdout.splitlines():
        if line.startswith("FIRST_COMMAND"):
            return float(line.split()[1]) - t0
    raise RuntimeError(f"no motion command seen: {p.stderr[-400:]}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 1..N per example (default 20)")
    ap.add_argument("--jobs", type=int, default=2, help="runs in parallel (default 2)")
    ap.add_argument("--only", default=",".join(CASES), help=f"comma-separated subset of {','.join(CASES)}")
    ap.add_argument("--mount", choices=["mobile", "fixed"], default="mobile", help="robot mount (default mobile)")
    ap.add_argument("--launch-runs", type=int, default=3, help="fresh processes timed from launch to the first motion command (0: skip)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    names = [n for n in args.only.split(",") if n]
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown case(s) {unknown}; known: {list(CASES)}", file=sys.stderr)
        return 2
    figures: dict[str, float] = {}
    ticks: list[float] = []
    ratios: list[float] = []
    rtfs: dict[str, list[float]] = {}
    rows = []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        for name in names:
            file, judge = CASES[name]
            runs = list(pool.map(lambda s: run_one(EXAMPLES / file, s, Path(tmp), args.mount), range(1, args.seeds + 1)))
            ok = exit0 = 0
            sims, walls = [], []
            for run in runs:
                r = run["report"]
                if r is None:
                    print(f"  {name} seed {run['seed']}: no report (exit {run['rc']}): {run['stderr']}")
                    continue
                met, why = judge(r)
                exit0 += run["rc"] == 0
                ok += met and run["rc"] == 0
                t = r["timing"]
                sims.append(t["sim_time"])
                walls.append(t["wall_time"])
                rtfs.setdefault(name, []).append(t["realtime_factor"])
                ticks.append(t["tick_ms"]["median"])
                for m in r.get("planned", []):
                    if m["toppra_s"] > 0.2 and m["executed_s"] > 0:
                        ratios.append(m["executed_s"] / m["toppra_s"])
                if not (met and run["rc"] == 0):
                    print(f"  {name} seed {run['seed']}: exit {run['rc']}, {why}; {r['reason'][:160]}")
            n = len(runs)
            rows.append((name, n, exit0, ok, statistics.median(sims) if sims else 0, statistics.median(walls) if walls else 0, statistics.median(rtfs.get(name, [0]))))
            figures[f"{name}_success_rate"] = ok / n if n else 0.0
            figures[f"{name}_exit0_rate"] = exit0 / n if n else 0.0
            figures[f"{name}_rtf_median"] = statistics.median(rtfs.get(name, [0]))
    if args.launch_runs:
        launch = [launch_to_first_command(EXAMPLES / CASES["cup"][0], args.mount) for _ in range(args.launch_runs)]
        figures["launch_to_first_command_s_median"] = statistics.median(launch)
        figures["launch_to_first_command_s_max"] = max(launch)
    print()
    print(f"mount: {args.mount}; seeds 1..{args.seeds}, --randomize")
    print(f"{'example':<14}{'runs':>5}{'exit 0':>8}{'success':>9}{'sim s':>8}{'wall s':>8}{'RTF':>6}")
    for name, n, e0, ok, sim, wall, rtf in rows:
        print(f"{name:<14}{n:>5}{e0:>8}{ok:>6}/{n:<2}{sim:>8.1f}{wall:>8.1f}{rtf:>6.1f}")
    if ticks:
        figures["tick_ms_median"] = statistics.median(ticks)
        figures["tick_ms_p95_of_run_medians"] = sorted(ticks)[int(0.95 * (len(ticks) - 1))]
    if ratios:
        figures["executed_over_toppra_median"] = statistics.median(ratios)
        figures["executed_over_toppra_max"] = max(ratios)
    print()
    print(f"engine overhead per control cycle (median over runs of the per-run median): {figures.get('tick_ms_median', 0):.3f} ms")
    if "launch_to_first_command_s_median" in figures:
        print(f"launch → first motion command: median {figures['launch_to_first_command_s_median']:.2f} s, max {figures['launch_to_first_command_s_max']:.2f} s ({args.launch_runs} runs)")
    print(f"executed / toppra duration per motion: median {figures.get('executed_over_toppra_median', 0):.3f}, max {figures.get('executed_over_toppra_max', 0):.3f}")
    if args.json:
        print(json.dumps({k: round(v, 4) for k, v in figures.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
