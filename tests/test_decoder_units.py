"""The decoder's machinery without a simulator: the lock-step bridge, the monitor's
transition log and statistics, the terminal rendering, and the builder's tree shape."""

from __future__ import annotations

import io

import py_trees
import pytest
from py_trees.common import Status

from lfo_bt.decoder.bridge import LockStep
from lfo_bt.decoder.display import TreeDisplay, render_snapshot
from lfo_bt.decoder.guards import Condition, HoldingGuard
from lfo_bt.decoder.monitor import TreeMonitor
from lfo_bt.tasks import Check


def test_lockstep_runs_one_period_per_advance_and_cancels():
    log = []

    def script(ls_ref):
        for k in range(3):
            log.append(k)
            ls_ref[0].wait_for_tick()
        log.append("end")

    ref = [None]
    ls = LockStep(lambda: script(ref))
    ref[0] = ls
    assert ls.advance() is False and log == [0]
    assert ls.advance() is False and log == [0, 1]
    ls.cancel()
    assert ls.done and log == [0, 1]  # interrupted between two periods, never reached "end"


def test_lockstep_hands_errors_to_the_tree():
    ls = LockStep(lambda: 1 / 0)
    assert ls.advance() is True and isinstance(ls.error, ZeroDivisionError)


class Countdown(py_trees.behaviour.Behaviour):
    def __init__(self, name, n):
        super().__init__(name)
        self.n = n

    def initialise(self):
        self.left = self.n

    def update(self):
        self.left -= 1
        self.feedback_message = f"{self.left} left"
        return Status.SUCCESS if self.left <= 0 else Status.RUNNING


def tree(holding):
    seq = py_trees.composites.Sequence("op", memory=True)
    seq.add_children([Condition("pre", lambda: Check(True, "ok")), HoldingGuard("holding cup", Countdown("carry", 3), holding, dt=0.1, debounce=0.15)])
    return seq


def tick(root, monitor, n):
    for k in range(n):
        root.tick_once()
        monitor.record(0.1 * (k + 1))


def test_monitor_logs_transitions_and_timings():
    root = tree(lambda: Check(True, "held"))
    mon = TreeMonitor(root)
    tick(root, mon, 3)
    assert root.status == Status.SUCCESS
    assert [(t.node, t.new) for t in mon.transitions if t.node == "carry"] == [("carry", "RUNNING"), ("carry", "SUCCESS")]
    s = mon.stats["carry"]
    assert s.successes == 1 and s.failures == 0 and s.elapsed == pytest.approx(0.2)
    assert mon.transitions[0].line().startswith("[   0.10s] pre INVALID -> SUCCESS -- ok")


def test_holding_guard_fails_after_debounce_with_reason():
    held = {"ok": True}
    root = tree(lambda: Check(held["ok"], "" if held["ok"] else "cup is not in the left hand"))
    root.children[1].decorated.n = 100
    mon = TreeMonitor(root)
    tick(root, mon, 2)
    held["ok"] = False
    tick(root, mon, 1)
    assert root.status == Status.RUNNING  # one lost cycle (0.1 s) is a flicker
    tick(root, mon, 1)
    assert root.status == Status.FAILURE  # 0.2 s lost > 0.15 s debounce
    assert "lost — cup is not in the left hand" in root.children[1].feedback_message
    assert root.children[1].decorated.status == Status.INVALID  # the carry was interrupted


def test_display_lines_off_a_tty_and_symbols_on_one():
    root = tree(lambda: Check(True, "held"))
    mon = TreeMonitor(root)
    out = io.StringIO()
    with TreeDisplay(mon, stream=out, live=False):
        tick(root, mon, 3)
    assert "carry INVALID -> RUNNING -- 2 left" in out.getvalue()
    text = io.StringIO()
    from rich.console import Console

    Console(file=text, width=100).print(render_snapshot(mon.snapshot()))
    shown = text.getvalue()
    assert "{-} op [✓]" in shown and "-^- holding cup [✓]" in shown and "--> carry [✓]" in shown
