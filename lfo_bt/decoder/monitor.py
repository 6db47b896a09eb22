"""Watching a running tree: status transitions, per-node timings and statistics.

BehaviorTree.CPP logs *transitions*, not ticks, and keeps per-node statistics that tests can
read; this is that, for py_trees.  The monitor is fed after every tick with the robot's
clock (simulated seconds) and produces an immutable :class:`Snapshot` that a display thread
may render at its own pace — nothing is rendered inside the tick.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

__all__ = ["NodeStats", "Transition", "NodeView", "Snapshot", "TreeMonitor", "node_kind"]


@dataclass
class NodeStats:
    """Running totals of one node."""

    name: str
    status: str = "INVALID"
    started: float | None = None  #: robot time it last went RUNNING [s]
    finished: float | None = None  #: robot time it last left RUNNING [s]
    elapsed: float = 0.0  #: robot time spent RUNNING, summed [s]
    successes: int = 0
    failures: int = 0
    ticks: int = 0
    feedback: str = ""


@dataclass(frozen=True)
class Transition:
    t: float
    node: str
    old: str
    new: str
    feedback: str
    #: what ``TreeMonitor.annotate`` says of the node as it leaves RUNNING (a task's posture
    #: agreement), printed by the line display on its own line
    note: str = ""

    def line(self) -> str:
        fb = f" -- {self.feedback}" if self.feedback else ""
        return f"[{self.t:7.2f}s] {self.node} {self.old} -> {self.new}{fb}"


@dataclass(frozen=True)
class NodeView:
    depth: int
    kind: str
    name: str
    status: str
    elapsed: float
    feedback: str
    is_tip: bool
    note: str = ""  #: ``TreeMonitor.annotate``'s text (a task's posture, demonstrated vs executed)


@dataclass(frozen=True)
class Snapshot:
    t: float
    nodes: tuple[NodeView, ...]


def node_kind(node: py_trees.behaviour.Behaviour) -> str:
    """py_trees' markers: ``{-}`` sequence with memory, ``[-]`` without, ``/_/`` parallel,
    ``-^-`` decorator, ``-->`` leaf."""
    if isinstance(node, py_trees.composites.Sequence):
        return "{-}" if node.memory else "[-]"
    if isinstance(node, py_trees.composites.Selector):
        return "{o}" if node.memory else "[o]"
    if isinstance(node, py_trees.composites.Parallel):
        return "/_/"
    if isinstance(node, py_trees.decorators.Decorator):
        return "-^-"
    return "-->"


@dataclass
class TreeMonitor:
    """Feed :meth:`record` after each tick; read :attr:`stats`, :attr:`transitions`, :meth:`snapshot`."""

    root: py_trees.behaviour.Behaviour
    on_transition: Callable[[Transition], None] | None = None
    stats: dict[str, NodeStats] = field(default_factory=dict)
    transitions: list[Transition] = field(default_factory=list)
    wall_start: float = field(default_factory=time.perf_counter)
    #: robot time between two snapshots when nothing changed [s]: a display redraws at 8 Hz,
    #: and building a view of a 60-node tree every 2 ms control cycle cost 11 % of a run
    snapshot_period: float = 0.1
    #: optional extra text per node, read when a snapshot is built and when a node leaves
    #: RUNNING (the decoder gives the posture watch's :meth:`annotation`); it must be cheap
    annotate: Callable[[py_trees.behaviour.Behaviour], str | None] | None = None
    _last: Snapshot | None = None

    def __post_init__(self) -> None:
        self._ids: dict[int, str] = {}
        # the builder's tree is fixed once built: walk it once, not every cycle
        self._nodes: list[tuple[py_trees.behaviour.Behaviour, NodeStats]] = []
        for node in self.root.iterate():
            st = NodeStats(node.name)
            self.stats[self._key(node)] = st
            self._nodes.append((node, st))
        self._last_t = 0.0
        self._last = self._build(0.0)

    def _key(self, node: py_trees.behaviour.Behaviour) -> str:
        key = self._ids.get(id(node))
        if key is None:
            key = node.name
            n = 2
            while key in self._ids.values():
                key = f"{node.name} #{n}"
                n += 1
            self._ids[id(node)] = key
        return key

    def record(self, t: float) -> None:
        """Compare every node with its last status at robot time ``t`` [s]."""
        changed = False
        self._last_t = t
        for node, s in self._nodes:
            new = node.status.name
            if node.status == Status.RUNNING:
                s.ticks += 1
            if new != s.status:
                if new == "RUNNING":
                    s.started = t
                elif s.status == "RUNNING" and s.started is not None:
                    s.finished = t
                    s.elapsed += t - s.started
                if new == "SUCCESS":
                    s.successes += 1
                elif new == "FAILURE":
                    s.failures += 1
                note = (self.annotate(node) or "") if self.annotate and s.status == "RUNNING" else ""
                tr = Transition(t, self._key(node), s.status, new, node.feedback_message or "", note)
                self.transitions.append(tr)
                if self.on_transition:
                    self.on_transition(tr)
                s.status = new
                changed = True
            s.feedback = node.feedback_message or ""  # live text: shown at the next snapshot
        if changed or self._last is None or t - self._last.t >= self.snapshot_period:
            self._last = self._build(t)

    def mark_failed(self, node: py_trees.behaviour.Behaviour, t: float, reason: str) -> None:
        """Show a node as failed after an exception, so no display stays stuck on RUNNING."""
        node.feedback_message = reason
        s = self.stats[self._key(node)]
        if s.status != "FAILURE":
            tr = Transition(t, self._key(node), s.status, "FAILURE", reason)
            self.transitions.append(tr)
            if self.on_transition:
                self.on_transition(tr)
            if s.status == "RUNNING" and s.started is not None:
                s.elapsed += t - s.started
                s.finished = t
            s.status, s.feedback = "FAILURE", reason
            s.failures += 1
        self._last_t = t
        self._last = self._build(t)

    def _build(self, t: float) -> Snapshot:
        tip = self.root.tip()
        views = []

        def walk(node: py_trees.behaviour.Behaviour, depth: int) -> None:
            s = self.stats[self._key(node)]
            elapsed = s.elapsed + (t - s.started if s.status == "RUNNING" and s.started is not None else 0.0)
            note = (self.annotate(node) or "") if self.annotate else ""
            views.append(NodeView(depth, node_kind(node), self._key(node), s.status, elapsed, s.feedback, node is tip, note))
            for child in node.children:
                walk(child, depth + 1)

        walk(self.root, 0)
        return Snapshot(t, tuple(views))

    def snapshot(self, fresh: bool = False) -> Snapshot:
        """The latest view; safe to read from another thread (an immutable object swap).
        It is rebuilt on every status change and every :attr:`snapshot_period` of robot time;
        ``fresh=True`` (the tick's own thread only, e.g. for the final report) rebuilds it now."""
        if fresh and self._last is not None:
            self._last = self._build(self._last_t)
        assert self._last is not None
        return self._last
