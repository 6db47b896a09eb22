"""Soak: many consecutive episodes in one process, one backend, the scene reset between them.

An evaluation worker runs thousands of episodes without restarting; a leak of memory, file
handles or threads per episode ends it.  This runs ``--episodes N`` (default 500) episodes of
one example task model on one MuJoCo backend — ``backend.reset(seed=i, randomize=True)``, then
``execute(...)`` — and samples, after every episode:

* resident memory (``VmRSS`` of ``/proc/self/status``) [MB], and its growth from episode
  ``--warmup`` (default 20: caches, placo's and numpy's pools fill first) to the last;
* open file descriptors (``/proc/self/fd``) and threads (``/proc/self/task``, native ones
  included), whose counts must return to what they were after the warm-up;
* the outcome (success rate) and the wall time per episode.

It passes when RSS grows < 5 % after the warm-up and no descriptors or threads are left over.
Usage: ``python benchmarks/bench_soak.py [--episodes 500] [--warmup 20] [--example
pick-carry-place-cup] [--every 10] [--json]``; with ``--json`` the last line is one JSON object.
Linux only (``/proc``).  The figures depend on the machine's load only through time.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"
RSS_GROWTH_LIMIT = 0.05  #: pass: resident memory grows less than this share after the warm-up


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def threads() -> int:
    return len(os.listdir("/proc/self/task"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=500)
    ap.add_argument("--warmup", type=int, default=20, help="episodes before the RSS baseline")
    ap.add_argument("--example", default="pick-carry-place-cup", help="task model in task_library/examples")
    ap.add_argument("--scene", default="kitchen")
    ap.add_argument("--every", type=int, default=10, help="print a row every N episodes")
    ap.add_argument("--max-wall-s", type=float, default=None,
                    help="stop after this many seconds (a busy machine); the table says how many episodes ran")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.episodes <= args.warmup:
        ap.error(f"--episodes must exceed --warmup ({args.warmup})")

    from lfo_bt.decoder import execute
    from lfo_bt.model.taskmodel import load_task_model
    from lfo_bt.plugins import get_registry

    doc = load_task_model(EXAMPLES / f"{args.example}.json")
    backend = get_registry().backend("mujoco")(args.scene, seed=0, randomize=True)
    rows: list[dict] = []
    base: dict | None = None
    print(f"soak: {args.episodes} episodes of {args.example} on one backend, reset between them")
    print(f"{'episode':>7} {'RSS MB':>8} {'vs warm-up':>10} {'fds':>4} {'threads':>7} {'ok':>6} {'s/episode':>9}")
    t_all = time.perf_counter()
    ok = 0
    try:
        for i in range(1, args.episodes + 1):
            if args.max_wall_s is not None and i > args.warmup + 1 and time.perf_counter() - t_all > args.max_wall_s:
                print(f"stopped after {i - 1} episodes: --max-wall-s {args.max_wall_s:g} s reached", flush=True)
                break
            t = time.perf_counter()
            backend.reset(seed=i, randomize=True)
            ex = execute(doc, backend, display="quiet")
            ok += ex.result.outcome == "success"
            if ex.result.outcome != "success":
                print(f"episode {i}: {ex.result.outcome}: {ex.result.reason}", flush=True)
            del ex
            gc.collect()
            row = {"episode": i, "rss_mb": rss_mb(), "fds": open_fds(), "threads": threads(),
                   "wall_s": time.perf_counter() - t}
            rows.append(row)
            if i == args.warmup:
                base = row
            growth = (row["rss_mb"] / base["rss_mb"] - 1.0) if base else float("nan")
            if i % args.every == 0 or i in (1, args.warmup, args.episodes):
                print(f"{i:7d} {row['rss_mb']:8.1f} {growth * 100:9.1f}% {row['fds']:4d} {row['threads']:7d} "
                      f"{ok:3d}/{i:<3d}{row['wall_s']:8.1f}", flush=True)
    finally:
        backend.close()
    assert base is not None
    last = rows[-1]
    done = last["episode"]
    after = rows[args.warmup - 1:]
    figures = {
        "episodes": done,
        "episodes_asked": args.episodes,
        "example": args.example,
        "success": ok,
        "rss_first_mb": rows[0]["rss_mb"],
        "rss_warmup_mb": base["rss_mb"],
        "rss_last_mb": last["rss_mb"],
        "rss_max_after_warmup_mb": max(r["rss_mb"] for r in after),
        "rss_growth_after_warmup": last["rss_mb"] / base["rss_mb"] - 1.0,
        "fds_warmup": base["fds"], "fds_last": last["fds"], "fds_max": max(r["fds"] for r in after),
        "threads_warmup": base["threads"], "threads_last": last["threads"], "threads_max": max(r["threads"] for r in after),
        "wall_s_median": sorted(r["wall_s"] for r in rows)[len(rows) // 2],
        "wall_s_total": time.perf_counter() - t_all,
    }
    leaks = []
    if figures["rss_growth_after_warmup"] >= RSS_GROWTH_LIMIT:
        leaks.append(f"RSS grew {figures['rss_growth_after_warmup']:.1%} after episode {args.warmup}")
    if last["fds"] > base["fds"]:
        leaks.append(f"{last['fds'] - base['fds']} file descriptor(s) left open")
    if last["threads"] > base["threads"]:
        leaks.append(f"{last['threads'] - base['threads']} thread(s) left running")
    figures["passed"] = not leaks
    print(f"\nRSS {figures['rss_warmup_mb']:.1f} MB after episode {args.warmup} → {figures['rss_last_mb']:.1f} MB after "
          f"{done} ({figures['rss_growth_after_warmup']:+.1%}; limit {RSS_GROWTH_LIMIT:.0%}); "
          f"fds {base['fds']} → {last['fds']}; threads {base['threads']} → {last['threads']}; "
          f"success {ok}/{done}; {figures['wall_s_median']:.1f} s per episode (median)")
    print(f"\n| episodes | success | RSS after {args.warmup} [MB] | RSS end [MB] | growth | fds | threads |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| {done} | {ok}/{done} | {base['rss_mb']:.1f} | {last['rss_mb']:.1f} | {figures['rss_growth_after_warmup']:+.1%} "
          f"| {base['fds']} → {last['fds']} | {base['threads']} → {last['threads']} |")
    print("PASS" if not leaks else "FAIL: " + "; ".join(leaks))
    if args.json:
        print(json.dumps(figures))
    return 0 if not leaks else 1


if __name__ == "__main__":
    sys.exit(main())
