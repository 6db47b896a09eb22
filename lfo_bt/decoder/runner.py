"""The fixed-rate control loop that executes a tree on a backend.

Each control cycle: tick the tree once (leaves set joint and hand targets), advance the
backend by one control period, record statuses.  The loop runs on robot time — as fast as
the simulation allows, or paced to the wall clock with ``realtime=True`` (viewer,
hardware), on ``time.perf_counter()`` deadlines rather than py_trees' drifting
``tick_tock``.  When the tree fails, the robot is brought to rest with a jerk-limited
ruckig stop from its current state before the run returns: a failed guard never leaves an
arm swinging.

An *interrupt* (Ctrl-C, SIGTERM: ``interrupt()`` returns a reason) is read between two
control cycles, never raised in the middle of one: the running branch is stopped (its
scripts unwind), the arm brakes with the same ruckig stop, and the run returns with
outcome ``"interrupted"`` so the caller still writes its report.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

from lfo_bt.backend import RobotFault
from lfo_bt.decoder.monitor import TreeMonitor

__all__ = ["RunResult", "run_tree"]


@dataclass
class RunResult:
    outcome: str  #: "success" | "failure" | "interrupted"
    reason: str
    sim_time: float  #: robot time at the end [s]
    wall_time: float  #: [s]
    cycles: int
    tick_seconds: list[float] = field(default_factory=list)  #: per-cycle engine time (tick) [s]

    @property
    def realtime_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def run_tree(
    root: py_trees.behaviour.Behaviour,
    context,
    monitor: TreeMonitor,
    max_time: float = 120.0,
    realtime: bool = False,
    interrupt: Callable[[], str | None] | None = None,
) -> RunResult:
    """Tick ``root`` until it succeeds or fails (or ``max_time`` [s] of robot time passes, or
    ``interrupt()`` returns a reason — it is polled once per control cycle)."""
    dt = context.dt
    t0_wall = time.perf_counter()
    t_start = context.time()
    cycles = 0
    ticks: list[float] = []
    reason = ""
    interrupted = False
    fault = False  # the backend stopped the robot itself (RobotFault): no stop of ours
    next_deadline = time.perf_counter()
    while True:
        a = time.perf_counter()
        try:
            root.tick_once()
        except Exception as exc:  # a bug in a behaviour must still stop the robot and show the node failed
            tip = root.tip() or root
            reason = f"{tip.name}: {type(exc).__name__}: {exc}"
            node = tip
            while node is not None:
                monitor.mark_failed(node, context.time() - t_start, reason)
                node = node.parent
            context.safe_stop()
            raise
        ticks.append(time.perf_counter() - a)
        try:
            context.step()
        except RobotFault as exc:
            fault, reason = True, str(exc)
            tip = root.tip() or root
            t = context.time() - t_start
            chain = [tip]
            while chain[-1].parent is not None:
                chain.append(chain[-1].parent)
            root.stop(Status.INVALID)
            for node in chain:
                monitor.mark_failed(node, t, reason)
            break
        cycles += 1
        t = context.time() - t_start
        monitor.record(t)
        if root.status in (Status.SUCCESS, Status.FAILURE):
            break
        why = interrupt() if interrupt is not None else None
        if why or t > max_time:
            tip = root.tip() or root
            if why:
                interrupted = True
                reason = f"interrupted ({why}) at {t:.2f} s in {tip.name}"
            else:
                reason = f"timed out after {max_time:.0f} s of robot time in {tip.name}"
            chain = [tip]
            while chain[-1].parent is not None:
                chain.append(chain[-1].parent)
            root.stop(Status.INVALID)
            for node in chain:  # the running branch shows as failed, not stuck on RUNNING
                monitor.mark_failed(node, t, reason)
            break
        if realtime:
            next_deadline += dt
            pause = next_deadline - time.perf_counter()
            if pause > 0:
                time.sleep(pause)
    ok = root.status == Status.SUCCESS and not interrupted
    if not ok:
        reason = reason or context.failure_reason() or (root.tip() or root).feedback_message or "the tree failed"
        if not fault:
            try:
                context.safe_stop()
            except RobotFault as exc:  # the robot failed during our stop: it stopped itself
                reason = f"{reason}; then {exc}"
    return RunResult(
        outcome="success" if ok else "interrupted" if interrupted else "failure",
        reason="" if ok else reason,
        sim_time=context.time() - t_start,
        wall_time=time.perf_counter() - t0_wall,
        cycles=cycles,
        tick_seconds=ticks,
    )
