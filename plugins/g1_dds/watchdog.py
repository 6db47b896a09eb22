"""When is the robot's state stale?  The judgement of the ``g1-dds`` receiver thread.

A state is fresh by the time *we* received it, on our clock (no clock offset to estimate).
What makes this hard on a loaded machine without real-time priority is the receiver
itself: if the control loop holds the GIL in a long C call, or the scheduler runs other
processes, the receiver wakes late, and the states that came meanwhile may still sit in
Cyclone's buffers — a receiver that judged at that moment would call a live robot dead.

So the receiver reports each of its wakes (:meth:`StateWatchdog.woke`), and a wake more
than ``held_s`` after the previous one means *the receiver* was held up: it does not judge
the robot until it has run on time again for ``confirm_s``.  Cyclone's own receive thread
can be starved too (it is one of our threads, and delivers into the reader): ``link_busy``,
when given, says whether data is waiting unread in our own UDP sockets — then the robot is
talking and our process is slow, and the verdict waits.  A robot that really went silent is
called stale within ``limit_s`` plus one wake plus ``confirm_s`` (the receiver wakes every
2 ms); whatever holds our process up, ``limit_s + hard_extra_s`` trips it anyway.  Pure
logic on given times, so it is tested without a robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable

__all__ = ["StateWatchdog"]


class StateWatchdog:
    """Staleness of the newest state, judged only while the receiver runs on time."""

    def __init__(self, limit_s: float = 0.05, held_s: float = 0.010, confirm_s: float = 0.003, hard_extra_s: float = 0.25,
                 link_busy: Callable[[], bool] | None = None):
        if not (0 < confirm_s < held_s < limit_s):
            raise ValueError(f"need 0 < confirm_s < held_s < limit_s, got {confirm_s}, {held_s}, {limit_s}")
        self.limit_s, self.held_s, self.confirm_s, self.hard_extra_s = limit_s, held_s, confirm_s, hard_extra_s
        self.received_s = -math.inf  #: when the newest state was taken [s, our clock]
        self._last_wake = -math.inf
        self._on_time_since = -math.inf
        self.held = 0  #: wakes that came late: the receiver itself was held up
        self.max_gap_s = 0.0  #: the longest gap between two wakes once states flow
        self.link_busy = link_busy
        self.deferred = 0  #: verdicts put off because data was waiting in our sockets

    def woke(self, now_s: float) -> None:
        """The receiver woke at ``now_s`` (call before taking the samples)."""
        gap = now_s - self._last_wake
        if gap > self.held_s:
            if math.isfinite(self._last_wake):
                self.held += 1
            self._on_time_since = now_s
        if math.isfinite(self.received_s):
            self.max_gap_s = max(self.max_gap_s, gap)
        self._last_wake = now_s

    def received(self, now_s: float) -> None:
        """A state was taken at the wake ``now_s``."""
        self.received_s = now_s

    def age_s(self, now_s: float) -> float:
        return now_s - self.received_s

    def stale(self, now_s: float) -> float | None:
        """The newest state's age [s] if it is to be called stale now, else None."""
        if not math.isfinite(self.received_s):
            return None  # nothing received yet: the connect timeout decides
        age = now_s - self.received_s
        if age <= self.limit_s:
            return None
        if age > self.limit_s + self.hard_extra_s:
            return age
        if now_s - self._on_time_since < self.confirm_s:
            return None  # the receiver itself is catching up
        if self.link_busy is not None and self.link_busy():
            self.deferred += 1
            return None  # the robot is talking: Cyclone has not delivered it yet
        return age
