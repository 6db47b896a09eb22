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
        ("wipe-table", None),  # checked below against the model's stroke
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
    if check is not None:
        assert check(rep["world"]), rep["world"]
    if operation == "wipe-table":
        wiped(rep, json.loads(model.read_text()))
    if operation == "open-drawer":  # letting go leaves the drawer where the robot pulled it
        assert rep["notes"]["release"][-1]["moved_m"] < 0.005, rep["notes"]["release"]


def wiped(rep: dict, model: dict) -> None:
    """The sponge was slid along the stroke the person showed and left lying on the wipe area.

    Measured from the simulation (the report's ``path_m``, position and tilt), not from what the
    wipe behaviour says: a robot that picked the sponge up and put it back, or never pressed
    it along the table, fails here."""
    w = rep["world"]
    sponge, area = w["objects"]["sponge"], w["areas"]["wipe-area"]
    stroke = next(t for op in model["operations"] for t in op["tasks"] if t["type"] == "PC-PC")["skill"]["trajectory"]
    shown_m = sum(math.dist(a, b) for a, b in zip(stroke[:-1], stroke[1:]))
    assert shown_m > 0.05, shown_m  # the person did wipe
    # the robot rounds the person's small loops (4 cm × 1 cm) within the wipe's 2 cm coverage
    # radius, so the sponge's path is shorter than the hand's (65 % here); not wiping leaves it
    # at the few centimetres of the transfer to the stroke's start
    assert sponge["path_m"] >= 0.5 * shown_m, (sponge["path_m"], shown_m)
    assert all(abs(p - c) <= s / 2 + 0.01 for p, c, s in zip(sponge["position"], area["center"], area["size"])), sponge
    assert sponge["tilt_deg"] < 15, sponge  # lying flat
    assert not any("sponge" in h["contacts"] for h in w["hands"].values())  # and let go
    # the PC-PC postcondition's own measurements, from the sponge–table contact
    assert rep["notes"]["wipe"]["force_in_band"] >= 0.8 and rep["notes"]["wipe"]["coverage"] >= 0.8
