"""The cup example over DDS: ``lfo-bt run --backend g1-dds --mount mobile`` against the G1
emulator (``lfo-bt emulate g1 --mount mobile``).

The same task model, the same tree, the same mount and the same world-state checks as the
direct MuJoCo run (``test_run_e2e.py``), with the same scene seed: only the robot is on the
other side of the DDS link, in another process, in real time (the run takes about as long as
the task's robot time).  The base walks through the locomotion service's velocity requests.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from conftest import EXAMPLES
from dds_support import CLIENT_PRIORITY, ROOT, Emulator, client_second, fresh_domain

WATCHDOG_MS = 50.0  # the backend's default, the limit

pytestmark = pytest.mark.sim


def inside(p, area) -> bool:
    return all(abs(a - c) <= s / 2 for a, c, s in zip(p, area["center"], area["size"]))


def run_once(report) -> tuple[subprocess.CompletedProcess, Emulator]:
    pytest.importorskip("cyclonedds")
    emulator = Emulator(fresh_domain(), "--seed", "3", "--randomize", "--mount", "mobile")
    try:
        p = subprocess.run(
            [sys.executable, "-m", "lfo_bt", "run", str(EXAMPLES / "pick-carry-place-cup.json"), "--report", str(report),
             "--backend", "g1-dds", "--mount", "mobile", "--network", "lo", "--domain", str(emulator.domain), "--display", "lines",
             "--backend-option", f"realtime_priority={CLIENT_PRIORITY}"],
            capture_output=True, text=True, timeout=300, cwd=ROOT, preexec_fn=client_second,
        )
    finally:
        emulator.finish()
    return p, emulator


def test_cup_ends_on_the_shelf_upright_and_released_over_dds(tmp_path):
    """One retry, only on the robot's own evidence: when the run stopped for a stale state and
    the emulator's summary says *it* went silent past the watchdog (a machine that starved the
    emulated robot), the watchdog was right and the backend is not at fault: run again on a
    fresh emulator.  A stale stop the emulator does not own is a failure at once."""
    report = tmp_path / "report.json"
    p, emulator = run_once(report)
    silence = emulator.longest_silence_ms()
    if p.returncode != 0 and "robot state stale" in p.stdout and silence is not None and silence > WATCHDOG_MS:
        print(f"the emulator went silent for {silence:.1f} ms (this machine starved it); running again")
        p, emulator = run_once(report)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:] + "\nemulator: " + "".join(emulator.lines)[-1500:]
    r = json.loads(report.read_text())
    cup = r["world"]["objects"]["cup"]
    assert inside(cup["position"], r["world"]["areas"]["shelf-top"])
    w, x, y, z = cup["quaternion"]
    assert math.degrees(math.acos(1 - 2 * (x * x + y * y))) < 15
    assert not any("cup" in h["contacts"] for h in r["world"]["hands"].values())
    assert r["outcome"] == "success" and r["reason"] == ""
    assert r["safety"]["max_limit_violation_rad"] < 0.02
    assert "grasp INVALID -> RUNNING" in p.stdout and p.stdout.rstrip().endswith("SUCCESS")
    names = {n["name"]: n for n in r["nodes"]}
    assert names["NC-NC"]["status"] == "SUCCESS" and names["NC-NC"]["elapsed"] > 0
    # it went over the link: robot time is the emulator's clock, and the report says how the link did
    b = r["backend"]
    assert b["name"] == "g1-dds" and b["stop"] is None and b["state_crc_refused"] == 0
    assert b["commands_sent"] >= r["timing"]["cycles"] and b["states_received"] > 3 * b["commands_sent"]
    assert b["state_age_ms"]["p50"] < 10  # the newest state when a period ends (the watchdog never tripped: stop is None)
    assert 0.8 < r["timing"]["realtime_factor"] < 1.2
    # the base went through the locomotion service: every velocity request answered with OK,
    # and the pose the decoder saw is the emulator's (its ground truth)
    assert r["mount"] == "mobile" and b["mount"] == "mobile"
    loco = b["locomotion"]
    assert loco["requests_sent"] > 0 and loco["replies_refused"] == [] and loco["replies_ok"] >= loco["requests_sent"] - 2, loco
    assert r["world"]["base"]["mount"] == "mobile"
    print("base", r["world"]["base"], "loco", loco, "receiver", b["receiver"], "robot time", r["timing"])
    print("emulator", "".join(emulator.lines).strip().splitlines()[-1])
