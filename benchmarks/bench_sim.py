"""Simulation speed of the kitchen scene: compile time and real-time factor (RTF).

Figures (one thread, headless, the backend's default 4 ms step at 125 Hz control):

* ``compile_first_s`` – the first build in a process (STL meshes read from disk);
* ``compile_s`` – later builds (MuJoCo caches decoded meshes), median;
* ``rtf_idle`` – robot holding its pose, nothing in contact;
* ``rtf_task_physics`` – physics only, during the scripted cup pick-and-place (contacts
  between fingers, cup, table and shelf);
* ``rtf_task_end_to_end`` – the same run including IK, toppra timing and guards;
* ``cup_task_sim_s`` / ``cup_task_wall_s`` – robot time and wall time of that run.

Usage: ``python benchmarks/bench_sim.py [--repeat 3] [--json]``; with ``--json`` the last
line of output is one JSON object of these figures.  Target: RTF ≥ 20.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="repetitions for medians (default 3)")
    ap.add_argument("--idle-seconds", type=float, default=5.0, help="robot time for the idle RTF [s]")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = ap.parse_args(argv)

    from plugins.mujoco_backend import MujocoBackend
    from lfo_bt.scene import get_scene
    from lfo_bt.testing.scripted import pick_and_place_cup

    compile_first_s = get_scene("kitchen").build().compile_time  # cold: mesh files read and decoded
    compile_s = statistics.median(get_scene("kitchen").build(seed=k, randomize=True).compile_time for k in range(args.repeat))

    b = MujocoBackend(seed=args.seed, randomize=True)
    idle = []
    for _ in range(args.repeat):
        b.reset(seed=args.seed, randomize=True)
        b.physics_wall_time = b.physics_sim_time = 0.0
        b.wait(args.idle_seconds)
        idle.append(b.physics_sim_time / b.physics_wall_time)

    from lfo_bt.motion.primitives import Primitives

    prims = Primitives(b)
    b.reset(seed=args.seed, randomize=True)
    pick_and_place_cup(b, prims)  # warm-up: toppra / placo imports and caches
    task_phys, task_e2e, sim_s, wall_s, ok = [], [], [], [], 0
    for k in range(args.repeat):
        b.reset(seed=args.seed + k, randomize=True)
        b.physics_wall_time = b.physics_sim_time = 0.0
        t0 = time.perf_counter()
        rep = pick_and_place_cup(b, prims)
        wall = time.perf_counter() - t0
        ok += rep.ok
        task_phys.append(b.physics_sim_time / b.physics_wall_time)
        task_e2e.append(b.physics_sim_time / wall)
        sim_s.append(b.physics_sim_time)
        wall_s.append(wall)
    b.close()

    fig = {
        "compile_first_s": round(compile_first_s, 3),
        "compile_s": round(compile_s, 3),
        "rtf_idle": round(statistics.median(idle), 1),
        "rtf_task_physics": round(statistics.median(task_phys), 1),
        "rtf_task_end_to_end": round(statistics.median(task_e2e), 1),
        "cup_task_sim_s": round(statistics.median(sim_s), 2),
        "cup_task_wall_s": round(statistics.median(wall_s), 2),
        "cup_task_success": f"{ok}/{args.repeat}",
        "timestep_s": 0.004,
        "control_hz": 125,
    }
    width = max(len(k) for k in fig)
    print(f"{'figure':<{width}}  value")
    print(f"{'-' * width}  -----")
    for k, v in fig.items():
        print(f"{k:<{width}}  {v}")
    if args.json:
        print(json.dumps(fig))
    return 0


if __name__ == "__main__":
    sys.exit(main())
