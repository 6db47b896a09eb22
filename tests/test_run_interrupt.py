"""Ctrl-C and SIGTERM during ``lfo-bt run``: the arm brakes (ruckig stop), the report is
written with outcome "interrupted" and the reason, and the exit is 130 / 143."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

from conftest import EXAMPLES

pytestmark = pytest.mark.sim


@pytest.mark.parametrize("sig,code,name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
def test_signal_during_run_brakes_reports_and_exits(tmp_path, sig, code, name):
    report = tmp_path / "r.json"
    p = subprocess.Popen(
        [sys.executable, "-m", "lfo_bt", "run", str(EXAMPLES / "pick-carry-place-cup.json"), "--report", str(report),
         "--display", "lines"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    seen = []
    try:
        for line in p.stdout:  # wait until the arm is moving: the grasp is under way
            seen.append(line)
            if "grasp" in line and "->" in line and "RUNNING" in line.split("->")[1]:
                break
        else:
            pytest.fail("the tree never started:\n" + "".join(seen) + p.stderr.read())
        time.sleep(0.5)  # a few hundred control cycles into the approach
        p.send_signal(sig)
        sent = time.monotonic()
        out, err = p.communicate(timeout=60)
        waited = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == code, err[-2000:]
    assert "Traceback" not in err, err
    assert waited < 20, waited  # a brake of about a second of robot time, not a full run
    r = json.loads(report.read_text())
    assert r["outcome"] == "interrupted"
    assert name in r["reason"] and "interrupted" in r["reason"]
    assert r["interrupt"] == {"signal": name, "exit_code": code}
    assert "safe_stop_s" in r["notes"]  # braked with the ruckig stop
    assert r["safety"]["final_joint_speed_max"] < 0.05, r["safety"]  # and left at rest
    assert r["safety"]["max_limit_violation_rad"] < 0.02
    assert f"INTERRUPTED: interrupted ({name}" in out
    # the task did not complete: the cup is not on the shelf
    cup, shelf = r["world"]["objects"]["cup"]["position"], r["world"]["areas"]["shelf-top"]
    assert not all(abs(c - m) <= s / 2 for c, m, s in zip(cup, shelf["center"], shelf["size"]))
