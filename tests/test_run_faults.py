"""Faults end in FAILURE with a reason, a safe stop and no joint-limit violation."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest

from conftest import EXAMPLES
from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model, validate_document
from lfo_bt.plugins import get_registry
from plugins.mujoco_faults import Knock, lock_articulation, remove_object

pytestmark = pytest.mark.sim


def backend(seed: int = 2):
    return get_registry().backend("mujoco")("kitchen", seed=seed, randomize=True)


def assert_safe(ex) -> None:
    assert ex.result.outcome == "failure" and ex.result.reason
    safety = ex.report["safety"]
    assert safety["max_limit_violation_rad"] < 0.02, safety
    assert safety["final_joint_speed_max"] < 0.05, safety  # brought to rest


def test_cup_removed_before_the_grasp():
    b = backend()
    remove_object(b, "cup")
    ex = execute(load_task_model(EXAMPLES / "pick-carry-place-cup.json"), b, display="quiet")
    assert_safe(ex)
    assert "precondition" in ex.result.reason and "cup is not in table-top" in ex.result.reason
    assert ex.report["planned"] == []  # nothing moved


def carrying(ctx) -> bool:
    return ctx.running is not None and ctx.running.name.startswith("NC-NC")


def test_cup_bumped_mid_carry_is_still_placed():
    """A realistic bump (5 N for 0.15 s) while carrying: the grasp rides it out, the holding
    guard does not trip, and the cup still ends on the shelf."""
    b = backend()
    bump = Knock("cup", force=(0.0, -5.0, 0.0), duration=0.15, when=carrying)  # sideways, away from the shelf
    ex = execute(load_task_model(EXAMPLES / "pick-carry-place-cup.json"), b, display="quiet", on_cycle=bump)
    assert bump.started is not None and bump.cycles_on >= int(0.15 * b.control_rate) - 1  # the bump happened
    assert ex.result.outcome == "success", ex.result.reason
    w = ex.report["world"]
    cup, shelf = w["objects"]["cup"]["position"], w["areas"]["shelf-top"]
    assert all(abs(p - c) <= s / 2 for p, c, s in zip(cup, shelf["center"], shelf["size"])), cup
    assert w["objects"]["cup"]["tilt_deg"] < 15


def test_cup_knocked_out_of_the_hand_mid_carry():
    b = backend()
    knock = Knock("cup", force=(0.0, -300.0, 150.0), duration=0.1, when=carrying)
    ex = execute(load_task_model(EXAMPLES / "pick-carry-place-cup.json"), b, display="quiet", on_cycle=knock)
    assert knock.started is not None
    assert_safe(ex)
    assert "holding cup" in ex.result.reason and "lost" in ex.result.reason
    assert "safe_stop_s" in ex.report["notes"]


def test_locked_fridge_door():
    b = backend()
    lock_articulation(b, "fridge-door")
    ex = execute(load_task_model(EXAMPLES / "open-fridge.json"), b, display="quiet")
    assert_safe(ex)
    assert "fridge-door" in ex.result.reason
    # the force limit (OR-RV's 10 N + 40 %) stops the pull before the arm strains on the latch
    assert "the fridge-door needs more than 14 N (limit 10 N + 40 %" in ex.result.reason, ex.result.reason
    assert ex.report["world"]["articulations"]["fridge-door"]["value"] < 0.01


def test_unreachable_target_exits_1(tmp_path):
    doc = json.loads((EXAMPLES / "pick-carry-place-cup.json").read_text())
    carry = doc["operations"][0]["tasks"][2]["skill"]["waypoints"]
    carry.append([1.4, 0.3, 0.95])  # 1.4 m in front of the robot
    validate_document(copy.deepcopy(doc))
    f = tmp_path / "far.json"
    f.write_text(json.dumps(doc))
    report = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(f), "--report", str(report), "--display", "lines", "--mount", "fixed"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 1, p.stdout[-1500:]
    r = json.loads(report.read_text())
    assert r["outcome"] == "failure" and "NC-NC" in r["reason"] and "no motion" in r["reason"]
    assert r["safety"]["max_limit_violation_rad"] < 0.02
    assert "FAILURE: NC-NC" in p.stdout
    # a walking robot finds no place to stand for it, and says so before anything moves
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(f), "--report", str(report), "--display", "lines", "--mount", "mobile"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 1, p.stdout[-1500:]
    r = json.loads(report.read_text())
    assert "stance" in r["reason"] and "no stance reaches the whole operation" in r["reason"]
    assert r["timing"]["sim_time"] < 1.0
