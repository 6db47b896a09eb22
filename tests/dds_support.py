"""Launching the G1 emulator for the DDS tests: one process per test module, on loopback,
in a DDS domain of its own per test run (so parallel runs never hear each other), killed in
teardown whatever happens.

Real-time priorities: when the tests run as root (CI does), the emulator runs round-robin
real-time (``--priority``) and the client's DDS threads too (``realtime_priority``) — on a
2-core machine shared with other jobs, a normal-priority Python process misses 50 ms of
robot state now and then, and the watchdog is right to stop it.  As another user they run
normally: the watchdog judges staleness only while its receiver thread runs on time
(plugins/g1_dds/watchdog.py), so a loaded machine should not trip it falsely.
``LFO_BT_DDS_NO_RT=client`` runs the client side without real-time priority even as root
(the emulator keeps it: it stands for the robot's own real-time computer), to check that;
``LFO_BT_DDS_NO_RT=1`` runs both sides without — then a loaded machine can starve the
emulator itself, which goes silent for 50 ms and more, and the watchdog is right to trip.
"""

from __future__ import annotations

import itertools
import re
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_NO_RT = os.environ.get("LFO_BT_DDS_NO_RT", "")
AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0 and _NO_RT in ("", "0", "client")
CLIENT_PRIORITY = 10 if AS_ROOT and _NO_RT != "client" else 0
_next = itertools.count()


def client_second() -> None:
    """``preexec_fn`` for a client process: it runs at nice +10, after the emulator.

    On a real G1 the robot's controller has a computer of its own; here the emulator shares
    two cores with the client, whose planning can take both.  Where real-time priority is
    refused (a container, even as root), the emulator at the same niceness as a planning
    client can miss its 2 ms period by 50 ms, and the client's watchdog rightly stops the run.
    """
    os.nice(10)


def fresh_domain() -> int:
    """A DDS domain id for this test run: from the process id, distinct per call (1..230).
    Under pytest-xdist each worker draws from its own residue class, so two workers never
    share a domain."""
    workers = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").lstrip("gw") or 0) % workers
    return 1 + worker + workers * ((os.getpid() * 13 + next(_next) * 37) % (230 // workers))


class Emulator:
    """``lfo-bt emulate g1`` as a child process, ready when it says so."""

    def __init__(self, domain: int, *extra: str, timeout_s: float = 60.0):
        self.domain = domain
        cmd = [sys.executable, "-m", "lfo_bt", "emulate", "g1", "--scene", "kitchen", "--network", "lo", "--domain", str(domain), *extra]
        if AS_ROOT:
            cmd += ["--priority", "20"]
        env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT, env=env)
        self.lines: list[str] = []
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line)
            if "g1 emulator ready" in line:
                return
        self.kill()
        raise RuntimeError("emulator did not start:\n" + "".join(self.lines))

    def finish(self) -> str:
        """Stop it (SIGTERM) and return what it printed from then on: its closing summary."""
        self.kill(signal.SIGTERM)
        return "".join(self.lines)

    def longest_silence_ms(self) -> float | None:
        """The longest gap between two states the emulator wrote, from its summary (after ``finish``)."""
        m = re.search(r"longest silence ([0-9.]+) ms", "".join(self.lines))
        return float(m.group(1)) if m else None

    def kill(self, sig: int = signal.SIGKILL) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                out, _ = self.proc.communicate(timeout=10)  # until it exits: its summary
                self.lines.append(out or "")
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if self.proc.stdout:
            self.proc.stdout.close()


@pytest.fixture(scope="module")
def emulator():
    pytest.importorskip("cyclonedds")
    emu = Emulator(fresh_domain(), "--seed", "3", "--randomize", "--mount", "mobile")
    try:
        yield emu
    finally:
        emu.kill(signal.SIGTERM)


def backend_options(emu: Emulator, **extra) -> dict:
    return {"network": "lo", "domain": emu.domain, "realtime_priority": CLIENT_PRIORITY, **extra}
