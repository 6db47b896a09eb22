"""Terminal rendering of a running tree.

On a TTY a rich ``Live`` redraws the tree on its own thread (8 Hz) from the monitor's latest
snapshot — the tick loop never renders.  Off a TTY (CI logs, pipes) it prints one line per
status change instead.  Symbols follow py_trees: ``✓`` success, ``✕`` failure, ``*``
running, ``-`` invalid; the running tip is bold; feedback after `` -- ``.
"""

from __future__ import annotations

import sys
from typing import TextIO

from rich.console import Console, Group
from rich.live import Live
from rich.text import Text

from lfo_bt.decoder.monitor import Snapshot, Transition, TreeMonitor

__all__ = ["render_snapshot", "TreeDisplay"]

_SYMBOL = {"SUCCESS": ("✓", "green"), "FAILURE": ("✕", "red"), "RUNNING": ("*", "yellow"), "INVALID": ("-", "dim")}


def render_snapshot(snap: Snapshot) -> Group:
    """The tree as rich text lines (also used for the final frame)."""
    lines = [Text(f"t = {snap.t:6.2f} s", style="dim")]
    for v in snap.nodes:
        sym, colour = _SYMBOL.get(v.status, ("?", ""))
        line = Text("    " * v.depth)
        line.append(f"{v.kind} ", style="dim")
        line.append(v.name, style="bold" if v.is_tip else "")
        line.append(f" [{sym}]", style=colour)
        if v.status != "INVALID" or v.elapsed:
            line.append(f" {v.elapsed:5.2f}s", style="dim")
        if v.feedback:
            line.append(f" -- {v.feedback}", style="italic")
        lines.append(line)
        if v.note:  # its own line: after a long feedback a terminal's width would crop it
            lines.append(Text("    " * v.depth + "    " + v.note, style="cyan"))
    return Group(*lines)


class TreeDisplay:
    """Context manager that shows a monitor live (TTY) or as transition lines (no TTY)."""

    def __init__(self, monitor: TreeMonitor, stream: TextIO | None = None, live: bool | None = None, quiet: bool = False):
        self.monitor = monitor
        self.stream = stream or sys.stdout
        self.live = (self.stream.isatty() if live is None else live) and not quiet
        self.quiet = quiet
        self._live: Live | None = None
        self.console = Console(file=self.stream, soft_wrap=True)
        if not self.live and not quiet:
            monitor.on_transition = self._print_transition

    def _print_transition(self, tr: Transition) -> None:
        print(tr.line(), file=self.stream, flush=True)
        if tr.note:  # once per task, as it ends: a log stays one line per change plus this
            print(f"{'':11}{tr.node}: {tr.note}", file=self.stream, flush=True)

    def __enter__(self) -> TreeDisplay:
        if self.live:
            self._live = Live(
                get_renderable=lambda: render_snapshot(self.monitor.snapshot()),
                console=self.console,
                refresh_per_second=8,
                transient=False,
            )
            self._live.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._live is not None:
            self._live.refresh()
            self._live.__exit__(None, None, None)
