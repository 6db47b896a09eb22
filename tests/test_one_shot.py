"""Issue 5 end to end, one shot: a synthesized person shows an operation once, the encoder
writes a task model, and the robot executes it at object positions it was not shown."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

pytestmark = pytest.mark.sim


def lfo(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lfo_bt", *args], capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize(
    "operation,check",
    [
        ("pick-carry-place-cup", lambda w: all(abs(p - c) <= s / 2 for p, c, s in zip(w["objects"]["cup"]["position"], w["areas"]["shelf-top"]["center"], w["areas"]["shelf-top"]["size"]))),
        ("open-fridge", lambda w: math.degrees(w["articulations"]["fridge-door"]["value"]) >= 60),
        ("open-drawer", lambda w: w["articulations"]["drawer"]["fraction_open"] >= 0.8),
        ("wipe-table", lambda w: not any("sponge" in h["contacts"] for h in w["hands"].values())),
    ],
)
def test_shown_once_done_elsewhere(tmp_path, operation, check):
    demo, model, report = tmp_path / "d.json", tmp_path / "t.json", tmp_path / "r.json"
    assert lfo("synth", operation, "--seed", "3", "-o", str(demo)).returncode == 0
    enc = lfo("encode", str(demo), "-o", str(model))
    assert enc.returncode == 0, enc.stderr
    assert lfo("validate", str(model)).returncode == 0
    r = lfo("run", str(model), "--randomize", "--seed", "4", "--report", str(report), "--display", "quiet")
    rep = json.loads(report.read_text())
    assert r.returncode == 0, rep["reason"]
    assert check(rep["world"]), rep["world"]
    if operation == "wipe-table":  # the PC-PC postcondition's measurements, from the sponge–table contact
        assert rep["notes"]["wipe"]["force_in_band"] >= 0.8 and rep["notes"]["wipe"]["coverage"] >= 0.8
