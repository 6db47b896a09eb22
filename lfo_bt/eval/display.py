"""What a person sees while and after an evaluation runs (rich).

On a terminal: one progress bar — trials done, successes so far, retries, elapsed and ETA.
Without one (a log, CI): one line per finished trial.  At the end: a table per model or
operation (successes/trials, Wilson 95 % interval, median and p95 robot time, real-time
factor, median and max of how far the grasps and the releases moved what they held), and the failure reasons grouped by the failing node.
"""

from __future__ import annotations

import math
import sys
from typing import Any, TextIO

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

__all__ = ["EvalDisplay", "summary_table", "failure_table"]


class EvalDisplay:
    """The live view; ``live=None`` picks a bar on a TTY, lines otherwise; ``quiet`` shows neither."""

    def __init__(self, total: int, done: int = 0, successes: int = 0, stream: TextIO | None = None, live: bool | None = None,
                 quiet: bool = False):
        out = stream or sys.stdout
        self.console = Console(file=out, highlight=False)
        if not self.console.is_terminal:  # a log file is not 80 columns wide: keep the tables on one line a row
            self.console = Console(file=out, highlight=False, width=160)
        self.live = self.console.is_terminal if live is None else live
        self.quiet = quiet
        self.total, self.done, self.ok, self.retried = total, done, successes, 0
        self.progress: Progress | None = None

    def __enter__(self) -> "EvalDisplay":
        if self.live and not self.quiet:
            self.progress = Progress(
                TextColumn("[bold]eval"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[status]}"),
                TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), console=self.console, transient=False,
            )
            self.progress.start()
            self._task = self.progress.add_task("trials", total=self.total, completed=self.done, status=self._status())
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.progress is not None:
            self.progress.stop()

    def _status(self) -> str:
        rate = f"{100 * self.ok / self.done:.0f} %" if self.done else "–"
        return f"success {self.ok}/{self.done} ({rate})" + (f" · retried {self.retried}" if self.retried else "")

    def note(self, text: str) -> None:
        if not self.quiet:
            self.console.print(text)

    def trial(self, rec: dict[str, Any]) -> None:
        self.done += 1
        self.ok += rec["outcome"] == "success"
        self.retried += bool(rec.get("retried"))
        if self.progress is not None:
            self.progress.update(self._task, completed=self.done, status=self._status())
        elif not self.quiet:
            t = rec.get("timing", {})
            what = "success" if rec["outcome"] == "success" else f"FAILURE {rec['failing_node']}: {rec['reason'][:100]}"
            extra = f" (retried: {rec['retried']})" if rec.get("retried") else ""
            robot = f"{t['robot_s']:.1f} s robot, " if "robot_s" in t else ""
            self.console.print(f"[{self.done:>{len(str(self.total))}}/{self.total}] {rec['id']} scene seed {rec['scene_seed']}: "
                               f"{what} ({robot}{t.get('trial_wall_s', rec.get('dispatch_wall_s') or 0.0):.1f} s wall){extra}", markup=False)


def _f(x: float | None, fmt: str) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _pair(median: float | None, top: float | None) -> str:
    """``median / max`` [mm], "–" where nothing was measured."""
    return "–" if median is None or (isinstance(median, float) and math.isnan(median)) else f"{median:.1f} / {top:.1f}"


def summary_table(rows: list[dict[str, Any]], one_shot: bool) -> Table:
    t = Table(title="success per " + ("operation" if one_shot else "model"), title_justify="left")
    t.add_column("operation" if one_shot else "model")
    if one_shot:
        t.add_column("demos", justify="right")
        t.add_column("not encoded", justify="right")
    for c in ("success", "rate", "Wilson 95 %", "robot s median", "robot s p95", "RTF", "retried", "lost",
              "grasp mm med/max", "release mm med/max"):
        t.add_column(c, justify="right")
    for r in rows:
        cells = [r["group"]]
        if one_shot:
            cells += [str(r["demos"]), str(r["encode_failures"])]
        cells += [f"{r['successes']}/{r['trials']}", f"{100 * r['rate']:.0f} %", f"{100 * r['ci_low']:.0f}–{100 * r['ci_high']:.0f} %",
                  _f(r["robot_s_median"], ".1f"), _f(r["robot_s_p95"], ".1f"), _f(r["rtf_median"], ".1f"), str(r["retried"]), str(r["lost"]),
                  _pair(r.get("grasp_mm_median"), r.get("grasp_mm_max")), _pair(r.get("release_mm_median"), r.get("release_mm_max"))]
        t.add_row(*cells)
    return t


def failure_table(rows: list[Any], width: int = 24) -> Table:
    t = Table(title="failure reasons (numbers masked as #)", title_justify="left")
    t.add_column("failing node")
    t.add_column("reason", overflow="fold")
    t.add_column("n", justify="right")
    t.add_column("", no_wrap=True)
    t.add_column("where")
    top = max((r.count for r in rows), default=1)
    for r in rows:
        bar = "█" * max(1, round(width * r.count / top))
        t.add_row(r.node, r.reason, str(r.count), bar, ", ".join(f"{g} {n}" for g, n in sorted(r.groups.items())))
    return t
