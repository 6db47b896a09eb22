"""The JSON report of a run (``lfo-bt run --report FILE``).

Shape (units: metres, radians or metres for articulations, seconds)::

    {"outcome": "success" | "failure" | "interrupted", "reason": str, "task_model": path, "scene": str,
     "seed": int | null, "randomize": bool,
     "timing": {"sim_time", "wall_time", "realtime_factor", "cycles", "control_dt",
                "tick_ms": {"median", "p95", "max"}},
     "nodes": [{"name", "kind", "depth", "status", "started", "elapsed", "successes", "failures", "feedback"}],
     "transitions": [{"t", "node", "old", "new", "feedback"}],
     "world": {"time", "objects": {NAME: {"position": [x, y, z], "quaternion": [w, x, y, z]}},
               "articulations": {NAME: {"value", "range": [lo, hi]}},
               "areas": {NAME: {"center", "size"}},
               "hands": {SIDE: {"force", "contacts": [body, …]}}},
     "checks": {...}}

Written atomically, so a crashed run never leaves half a report.
"""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from lfo_bt.decoder.monitor import TreeMonitor
from lfo_bt.fileio import atomic_write
from lfo_bt.decoder.runner import RunResult

__all__ = ["build_report", "write_report"]


def _clean(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, set, frozenset)):
        return [_clean(v) for v in (sorted(x) if isinstance(x, (set, frozenset)) else x)]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        return round(float(x), 6)
    if isinstance(x, np.integer):
        return int(x)
    return x


def build_report(result: RunResult, monitor: TreeMonitor, world: dict[str, Any], **meta: Any) -> dict[str, Any]:
    tick_ms = np.asarray(result.tick_seconds or [0.0]) * 1e3
    snap = monitor.snapshot(fresh=True)
    nodes = []
    for v in snap.nodes:
        s = monitor.stats[v.name]
        nodes.append(
            {"name": v.name, "kind": v.kind, "depth": v.depth, "status": s.status, "started": s.started,
             "elapsed": v.elapsed, "successes": s.successes, "failures": s.failures, "feedback": s.feedback}
        )
    return _clean(
        {
            "outcome": result.outcome,
            "reason": result.reason,
            **meta,
            "timing": {
                "sim_time": result.sim_time,
                "wall_time": result.wall_time,
                "realtime_factor": result.realtime_factor,
                "cycles": result.cycles,
                "tick_ms": {"median": float(np.median(tick_ms)), "p95": float(np.percentile(tick_ms, 95)), "max": float(tick_ms.max())},
            },
            "nodes": nodes,
            "transitions": [t.__dict__ for t in monitor.transitions],
            "world": world,
        }
    )


def write_report(report: dict[str, Any], path: str | os.PathLike[str]) -> None:
    atomic_write(path, json.dumps(report, indent=2, allow_nan=False) + "\n")
