"""The evaluation's figures, as PNG bytes (matplotlib's object API on the Agg canvas, so no
display and no global pyplot state).

* success rate per group with its Wilson 95 % interval;
* robot time per trial, successes and failures stacked;
* failure reasons, grouped by the failing node.
"""

from __future__ import annotations

import io
import math
from typing import Any

__all__ = ["success_rate_png", "durations_png", "failure_reasons_png"]

_OK, _FAIL = "#2e8b57", "#c0392b"


def _figure(w: float, h: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def success_rate_png(rows: list[dict[str, Any]], title: str = "") -> bytes:
    """Horizontal bars: successes/trials per group, whiskers the Wilson 95 % interval."""
    fig = _figure(7.0, 1.2 + 0.55 * max(1, len(rows)))
    ax = fig.add_subplot()
    names = [r["group"] for r in rows][::-1]
    rate = [100 * r["rate"] for r in rows][::-1]
    # clipped at 0: at a rate of 0 or 1 the Wilson bound can land a rounding error past it
    lo = [max(0.0, 100 * (r["rate"] - r["ci_low"])) for r in rows][::-1]
    hi = [max(0.0, 100 * (r["ci_high"] - r["rate"])) for r in rows][::-1]
    y = range(len(rows))
    ax.barh(list(y), rate, color=_OK, alpha=0.85, height=0.6)
    ax.errorbar(rate, list(y), xerr=[lo, hi], fmt="none", ecolor="black", capsize=4, lw=1.2)
    for yi, r in zip(y, rows[::-1]):
        ax.text(101.5, yi, f"{r['successes']}/{r['trials']}  [{100 * r['ci_low']:.0f}–{100 * r['ci_high']:.0f} %]", va="center", fontsize=9)
    ax.set_yticks(list(y), names)
    ax.set_xlim(0, 135)
    ax.set_xticks([0, 20, 40, 60, 80, 100])
    ax.set_xlabel("success rate [%] (whiskers: Wilson 95 % interval)")
    ax.set_title(title or "success rate per operation")
    ax.spines[["top", "right"]].set_visible(False)
    ax.grid(axis="x", alpha=0.3)
    return _png(fig)


def durations_png(records: list[dict[str, Any]]) -> bytes:
    """Histogram of the robot time of every trial that ran, successes and failures stacked."""
    fig = _figure(7.0, 3.6)
    ax = fig.add_subplot()
    ok = [r["timing"]["robot_s"] for r in records if r["outcome"] == "success" and "robot_s" in r.get("timing", {})]
    bad = [r["timing"]["robot_s"] for r in records if r["outcome"] != "success" and "robot_s" in r.get("timing", {})]
    allv = ok + bad
    if allv:
        lo, hi = min(allv), max(allv)
        bins = max(5, min(30, int(math.sqrt(len(allv)) * 2)))
        edges = [lo + (hi - lo + 1e-9) * i / bins for i in range(bins + 1)]
        ax.hist([ok, bad], bins=edges, stacked=True, color=[_OK, _FAIL], label=[f"success ({len(ok)})", f"failure ({len(bad)})"])
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no trial ran", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("robot time per trial [s]")
    ax.set_ylabel("trials")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_title("duration of each trial (robot time)")
    ax.grid(axis="y", alpha=0.3)
    return _png(fig)


def failure_reasons_png(rows: list[Any], top: int = 15) -> bytes:
    """Horizontal bars: failed trials per (failing node, reason), most frequent on top."""
    rows = rows[:top]
    fig = _figure(9.0, 1.2 + 0.45 * max(1, len(rows)))
    ax = fig.add_subplot()
    if rows:
        labels = [f"{r.node}: {r.reason[:60]}" for r in rows][::-1]
        ax.barh(range(len(rows)), [r.count for r in rows][::-1], color=_FAIL, height=0.6)
        ax.set_yticks(range(len(rows)), labels, fontsize=8)
        ax.set_xlabel("failed trials")
        ax.xaxis.get_major_locator().set_params(integer=True)
    else:
        ax.text(0.5, 0.5, "no failures", ha="center", va="center", transform=ax.transAxes)
        ax.set_yticks([])
    ax.set_title("failure reasons, by failing node")
    ax.grid(axis="x", alpha=0.3)
    return _png(fig)
