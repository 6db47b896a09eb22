"""Numbers a person reads from many trials: success rates with Wilson 95 % intervals, robot
time, real-time factor, and failure reasons grouped by the node that failed.

Why Wilson: with 2–50 trials per operation the normal-approximation interval runs past 0 and
1 and is far too narrow near them (7/7 is not "100 ± 0 %"); Wilson's score interval stays
inside [0, 1] and keeps its coverage at small n.
"""

from __future__ import annotations

import math
import re
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["wilson", "percentile", "GroupStats", "group_stats", "failure_key", "failure_histogram", "trial_displacement_mm"]

Z95 = 1.959963984540054  #: the standard normal's 97.5 % quantile


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion; ``(0, 1)`` for ``n == 0``."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    # the interval holds p exactly: rounded, 10/10 gave an upper bound of 1 − 1e-16 < p,
    # and the plot's whisker length came out negative (matplotlib refuses: eval crashed)
    return min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half))


def percentile(xs: Sequence[float], q: float) -> float:
    """Linear-interpolated percentile ``q`` in [0, 100] (NaN for no data)."""
    if not xs:
        return math.nan
    s = sorted(xs)
    k = (len(s) - 1) * q / 100.0
    lo, hi = math.floor(k), math.ceil(k)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


@dataclass
class GroupStats:
    """One model's or operation's row of the summary table."""

    group: str
    trials: int
    successes: int
    rate: float
    ci_low: float
    ci_high: float
    robot_s_median: float
    robot_s_p95: float
    rtf_median: float
    demos: int = 0
    encode_failures: int = 0
    retried: int = 0
    lost: int = 0  #: trials the engine lost (timeout, worker died twice)
    criterion: str = ""
    #: [mm] how far the grasps and releases moved what they held (``notes["grasp"]`` /
    #: ``notes["release"]`` of each report, at the handle for a door): median and max over the
    #: trials of each trial's largest; NaN where no trial grasped or released
    grasp_mm_median: float = math.nan
    grasp_mm_max: float = math.nan
    release_mm_median: float = math.nan
    release_mm_max: float = math.nan

    def as_dict(self) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(self).items()}


def trial_displacement_mm(record: dict[str, Any], kind: str) -> float | None:
    """A trial's largest ``kind`` ("grasp" | "release") displacement [mm], from its report's
    notes (``moved_m``; a report from before it existed: a distance's ``moved``); None if none."""
    xs = [n.get("moved_m", n.get("moved") if n.get("unit") == "m" else None) for n in (record.get("notes") or {}).get(kind) or []]
    xs = [1000.0 * x for x in xs if x is not None]
    return max(xs) if xs else None


def group_stats(group: str, records: Iterable[dict[str, Any]], criterion: str = "") -> GroupStats:
    recs = list(records)
    moved = {k: [x for x in (trial_displacement_mm(r, k) for r in recs) if x is not None] for k in ("grasp", "release")}
    n = len(recs)
    ok = sum(r["outcome"] == "success" for r in recs)
    lo, hi = wilson(ok, n)
    robot = [r["timing"]["robot_s"] for r in recs if "robot_s" in r.get("timing", {})]
    rtf = [r["timing"]["realtime_factor"] for r in recs if "realtime_factor" in r.get("timing", {})]
    demos = {r["demo"] for r in recs if r.get("demo") is not None}
    return GroupStats(
        group=group, trials=n, successes=ok, rate=ok / n if n else 0.0, ci_low=lo, ci_high=hi,
        robot_s_median=statistics.median(robot) if robot else math.nan, robot_s_p95=percentile(robot, 95),
        rtf_median=statistics.median(rtf) if rtf else math.nan, demos=len(demos),
        encode_failures=sum(r.get("failing_node") == "encode" for r in recs),
        retried=sum(bool(r.get("retried")) for r in recs), lost=sum(r.get("failing_node") == "(engine)" for r in recs),
        criterion=criterion,
        grasp_mm_median=statistics.median(moved["grasp"]) if moved["grasp"] else math.nan,
        grasp_mm_max=max(moved["grasp"], default=math.nan),
        release_mm_median=statistics.median(moved["release"]) if moved["release"] else math.nan,
        release_mm_max=max(moved["release"], default=math.nan),
    )


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def failure_key(record: dict[str, Any]) -> tuple[str, str]:
    """(failing node, reason with its numbers masked): ``door 41°/68°`` and ``door 12°/68°``
    are one reason; the node keeps its own name (``grasp``, ``RV-RV``, ``criterion``)."""
    reason = _NUMBER.sub("#", record.get("reason") or "").strip()
    if len(reason) > 90:
        reason = reason[:89] + "…"
    return record.get("failing_node") or "?", reason


@dataclass
class FailureRow:
    node: str
    reason: str
    count: int
    groups: dict[str, int] = field(default_factory=dict)


def failure_histogram(records: Iterable[dict[str, Any]]) -> list[FailureRow]:
    """Failed trials counted by (node, reason), most frequent first, with the groups they hit."""
    rows: dict[tuple[str, str], FailureRow] = {}
    for r in records:
        if r["outcome"] == "success":
            continue
        k = failure_key(r)
        row = rows.setdefault(k, FailureRow(k[0], k[1], 0))
        row.count += 1
        row.groups[r["group"]] = row.groups.get(r["group"], 0) + 1
    return sorted(rows.values(), key=lambda x: (-x.count, x.node, x.reason))
