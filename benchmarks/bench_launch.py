"""Launch → first motion command of ``lfo-bt run`` (issue 13: ≤ 1.5 s).

Spawns fresh ``lfo-bt run`` processes on the cup example and times, from the spawn, the first
motion command the MuJoCo backend receives (a joint target or a base velocity command).

Usage: ``python benchmarks/bench_launch.py [--runs 5] [--mount mobile|fixed] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "task_library" / "examples" / "pick-carry-place-cup.json"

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


def launch_to_first_command(mount: str) -> float:
    """Seconds from spawning a fresh ``lfo-bt run`` to its first motion command [s]."""
    t0 = time.time()
    p = subprocess.run([sys.executable, "-c", _PROBE, "run", str(EXAMPLE), "--display", "quiet", "--mount", mount, "--max-time", "2"],
                       capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"}, cwd=ROOT)
    for line in p.stdout.splitlines():
        if line.startswith("FIRST_COMMAND"):
            return float(line.split()[1]) - t0
    raise RuntimeError(f"no motion command seen: {p.stderr[-400:]}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--mount", choices=["mobile", "fixed"], default="mobile")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    launch_to_first_command(args.mount)  # warm the disk caches (slim URDF, meshes)
    xs = [launch_to_first_command(args.mount) for _ in range(args.runs)]
    print(f"launch → first motion command ({args.mount} mount, {args.runs} runs): median {statistics.median(xs):.2f} s, "
          f"min {min(xs):.2f} s, max {max(xs):.2f} s; load average {os.getloadavg()[0]:.1f}")
    if args.json:
        print(json.dumps({"launch_to_first_command_s_median": statistics.median(xs), "max": max(xs), "load": os.getloadavg()[0]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
