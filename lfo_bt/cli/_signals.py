"""SIGINT and SIGTERM while the robot moves: brake, report, then exit 130 / 143.

Python's default turns Ctrl-C into a ``KeyboardInterrupt`` raised wherever the main thread
happens to be — mid-cycle, mid-plan — and SIGTERM kills the process outright: either way
the arm is left wherever it was and no report is written.  While :class:`StopSignals` is
active, a signal only records itself; the control loop polls :meth:`StopSignals.reason`
between two cycles, stops the tree, brakes with the context's ruckig stop and returns
outcome ``"interrupted"``; ``lfo-bt run`` writes its report and exits with
:attr:`StopSignals.exit_code` (128 + the signal number, as a shell reports it).  Further
signals during the brake are ignored: the brake lasts about a second of robot time.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType
from typing import Any

__all__ = ["StopSignals"]

_NAMES = {signal.SIGINT: "SIGINT, Ctrl-C", signal.SIGTERM: "SIGTERM"}


class StopSignals:
    """Context manager: record SIGINT / SIGTERM instead of acting on them (main thread only)."""

    def __init__(self) -> None:
        self.received: int | None = None
        self._previous: dict[int, Any] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.received is None:
            self.received = signum

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in _NAMES:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def reason(self) -> str | None:
        """``"SIGINT, Ctrl-C"`` / ``"SIGTERM"`` once a signal came, else None (polled per cycle)."""
        return _NAMES.get(self.received) if self.received is not None else None

    @property
    def signal_name(self) -> str | None:
        return signal.Signals(self.received).name if self.received is not None else None

    @property
    def exit_code(self) -> int:
        """128 + the signal number: 130 for SIGINT, 143 for SIGTERM."""
        return 128 + int(self.received or 0)
