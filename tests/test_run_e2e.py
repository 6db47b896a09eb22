"""End to end: ``lfo-bt run`` executes the example task models in MuJoCo.

One randomized seed per example here, judged from the report's world state; the sweep over
20 seeds with its success table is ``benchmarks/bench_run.py``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXAMPLES

pytestmark = pytest.mark.sim


def run(tmp_path, example: str, *extra: str) -> tuple[subprocess.CompletedProcess, dict | None]:
    report = tmp_path / "report.json"
    p = subprocess.run(
        [sys.executable, "-m", "lfo_bt", "run", str(EXAMPLES / example), "--report", str(report), *extra],
        capture_output=True, text=True, timeout=600,
    )
    return p, (json.loads(report.read_text()) if report.exists() else None)


def released_within(r: dict, limit_m: float = 0.005) -> None:
    """Every release of the run moved what it let go of less than ``limit_m`` (at the handle
    for a door; the release skill's own measurement in the report's notes, issue 12)."""
    rel = r["notes"]["release"]
    assert rel and all(n["moved_m"] < limit_m for n in rel), rel


def inside(p, area) -> bool:
    return all(abs(a - c) <= s / 2 for a, c, s in zip(p, area["center"], area["size"]))


def test_cup_ends_on_the_shelf_upright_and_released(tmp_path):
    # seed 4: the arm re-shapes most at the carry's start (issue 12).  Timed as one leap, that
    # carry took 19.6 s, the held cup crept 1.6 cm down the hand and over the index finger,
    # and the release moved it 18 mm; split, the carry is under 12 s and the release < 5 mm
    p, r = run(tmp_path, "pick-carry-place-cup.json", "--randomize", "--seed", "4")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    cup = r["world"]["objects"]["cup"]
    assert inside(cup["position"], r["world"]["areas"]["shelf-top"])
    w, x, y, z = cup["quaternion"]
    tilt = math.degrees(math.acos(1 - 2 * (x * x + y * y)))
    assert tilt < 15
    assert not any("cup" in h["contacts"] for h in r["world"]["hands"].values())
    assert r["outcome"] == "success" and r["reason"] == ""
    assert r["safety"]["max_limit_violation_rad"] < 0.02
    released_within(r)
    assert r["notes"]["grasp"][0]["moved_m"] <= 0.010  # the resting cup stays put while gripped
    carry = [m for m in r["planned"] if m["what"] == "carry cup"]
    assert carry and carry[0]["executed_s"] < 12.0, carry
    # the live display falls back to one line per status change off a TTY
    assert "grasp INVALID -> RUNNING" in p.stdout and p.stdout.rstrip().endswith("SUCCESS")
    names = {n["name"]: n for n in r["nodes"]}
    assert names["NC-NC"]["status"] == "SUCCESS" and names["NC-NC"]["elapsed"] > 0
    # the model's forces: NC-PC pressed the cup with its 2 N (±30 %), PC-NC lifted within 2 N + 40 %
    f = {t["type"]: t["force"] for t in r["tasks"] if "force" in t}
    assert f["NC-PC"]["demonstrated_N"] == f["NC-PC"]["commanded_N"] == 2.0
    assert abs(f["NC-PC"]["measured_N"] - 2.0) <= 0.6 and f["NC-PC"]["within"]
    assert f["PC-NC"]["limit_N"] == pytest.approx(2.8) and f["PC-NC"]["measured_N"] <= 2.8


def test_fridge_door_opens_past_60_degrees(tmp_path):
    p, r = run(tmp_path, "open-fridge.json", "--randomize", "--seed", "5")
    assert p.returncode == 0, p.stdout[-2000:]
    door = r["world"]["articulations"]["fridge-door"]
    assert math.degrees(door["value"]) >= 60 and door["range"][1] > door["value"]
    released_within(r)  # letting go does not swing the door back


def test_drawer_opens_80_percent(tmp_path):
    p, r = run(tmp_path, "open-drawer.json", "--randomize", "--seed", "6")
    assert p.returncode == 0, p.stdout[-2000:]
    d = r["world"]["articulations"]["drawer"]
    assert (d["value"] - d["range"][0]) / (d["range"][1] - d["range"][0]) >= 0.8
    released_within(r)


def test_drawer_opened_and_closed_again(tmp_path):
    p, r = run(tmp_path, "close-drawer.json", "--randomize", "--seed", "7")
    assert p.returncode == 0, p.stdout[-2000:]
    d = r["world"]["articulations"]["drawer"]
    assert d["value"] - d["range"][0] <= 0.006
    changes = [t for t in r["transitions"] if t["node"].startswith("PR-PR") and not t["node"].endswith("?") and t["new"] == "SUCCESS"]
    assert len(changes) == 2  # out, then back
    released_within(r)


def test_report_has_every_area_and_free_object(tmp_path):
    p, r = run(tmp_path, "open-drawer.json", "--max-time", "0.5")
    assert p.returncode == 1 and r["outcome"] == "failure" and "timed out" in r["reason"]
    assert {"table-top", "shelf-top", "fridge-door-handle", "drawer-handle", "wipe-area"} <= set(r["world"]["areas"])
    assert {"cup", "sponge"} <= set(r["world"]["objects"])
    for o in r["world"]["objects"].values():
        assert len(o["position"]) == 3 and np.isclose(np.linalg.norm(o["quaternion"]), 1.0, atol=1e-3)


def test_bad_input_is_exit_2_and_writes_no_report(tmp_path, minimal_doc):
    minimal_doc["operations"][0]["tasks"][-1]["skill"]["location"] = "moon-top"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(minimal_doc))
    report = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(bad), "--report", str(report)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "operations[0].tasks[4].skill.location: no area 'moon-top'" in p.stderr
    assert not report.exists()
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(EXAMPLES / "open-drawer.json"), "--scene", "attic"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "unknown scene 'attic'" in p.stderr
