"""Reach on a walking G1: the stance chooser, the kitchen rearranged, and retargeting.

Issue 13's tests: a stance test with the cabinet 8 cm further away, the drawer opened from a
start pose turned 15°, and a 110° door demonstration executed as far as it safely goes with
the report saying why.  Seed sweeps are in ``benchmarks/``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXAMPLES

pytest.importorskip("placo")


def _scene_file(tmp_path, **layout) -> str:
    f = tmp_path / "kitchen_variant.py"
    args = ", ".join(f"{k}={v!r}" for k, v in layout.items())
    f.write_text(f"from scenes.kitchen import KitchenScene\nscene = KitchenScene({args})\n")
    return str(f)


def _run(tmp_path, model, *extra: str) -> tuple[subprocess.CompletedProcess, dict | None]:
    report = tmp_path / "report.json"
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", str(model), "--report", str(report), "--display", "lines", *extra],
                       capture_output=True, text=True, timeout=600)
    return p, (json.loads(report.read_text()) if report.exists() else None)


def test_stance_chooser_stays_for_a_reach_and_walks_for_a_point_beyond_it():
    from lfo_bt.motion.ik import GRASP_POINT_CUP
    from lfo_bt.motion.kinematics import load_kinematics, pose_matrix
    from lfo_bt.motion.stance import choose_stance

    kin = load_kinematics(mount="mobile")
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    kin.set_q(np.zeros(len(kin.controlled_joints)))
    near = choose_stance(kin, "right", [[0.30, -0.20, 0.85]], GRASP_POINT_CUP["right"])
    assert near.source == "here" and np.allclose(near.base_q, 0.0)
    far_point = [0.78, -0.20, 0.90]  # beyond the arm's reach from where the robot stands
    far = choose_stance(kin, "right", [far_point, [0.60, -0.25, 0.85]], GRASP_POINT_CUP["right"])
    assert far.feasible and far.source != "here"
    assert far.base_q[0] > 0.05  # it steps toward the points
    assert max(far.residuals_m) <= 0.01
    assert np.allclose(kin.base_q(), 0.0)  # the model is left where it was


@pytest.mark.sim
def test_drawer_opens_with_the_cabinet_8_cm_further_away(tmp_path):
    scene = _scene_file(tmp_path, cabinet_offset=(0.08, 0.0, 0.0))
    p, r = _run(tmp_path, EXAMPLES / "open-drawer.json", "--scene", scene, "--mount", "mobile")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    drawer = r["world"]["articulations"]["drawer"]
    assert drawer["fraction_open"] >= 0.6
    assert r["notes"]["stances"][0]["source"] in ("here", "ik", "mean", "ring")  # a stance was chosen before the grasp


@pytest.mark.sim
def test_drawer_opens_from_a_start_pose_turned_15_degrees(tmp_path):
    scene = _scene_file(tmp_path, robot_start=(0.0, 0.0, math.radians(15)))
    p, r = _run(tmp_path, EXAMPLES / "open-drawer.json", "--scene", scene, "--mount", "mobile")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert r["world"]["articulations"]["drawer"]["fraction_open"] >= 0.6
    assert r["world"]["base"]["pose"][2] == pytest.approx(math.radians(15), abs=math.radians(8))  # it really stood turned


@pytest.mark.sim
def test_a_110_degree_door_is_retargeted_and_the_report_says_why(tmp_path):
    model = json.loads((EXAMPLES / "open-fridge.json").read_text())
    for t in model["operations"][0]["tasks"]:
        if t["type"] == "RV-RV":
            t["skill"]["angle"] = math.radians(110.0)
    f = tmp_path / "fridge-110.json"
    f.write_text(json.dumps(model))
    p, r = _run(tmp_path, f, "--mount", "mobile")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    door = math.degrees(r["world"]["articulations"]["fridge-door"]["value"])
    assert door >= 60.0  # open, by the RV-RV postcondition's measure
    ret = r["retargeted"]
    assert ret and all(e["task"] == "RV-RV" and e["demonstrated"] == pytest.approx(110.0) for e in ret)
    assert min(e["executed"] for e in ret) < 110.0 and all(e["why"] for e in ret)


@pytest.mark.sim
def test_the_fridge_opens_with_its_cabinet_moved_8_cm_and_turned_10_degrees_and_the_robot_turned(tmp_path):
    """The kitchen's variation at its bounds (issue 13 item 5): the task model, written for the
    nominal kitchen, is moved onto the turned cabinet (notes.site), and the robot, started 7 cm
    off and turned 15°, walks to a stance before it grasps."""
    scene = _scene_file(tmp_path, cabinet_offset=(0.06, -0.05, 0.0), cabinet_yaw=math.radians(-10.0),
                        robot_start=(0.05, 0.05, math.radians(15.0)))
    p, r = _run(tmp_path, EXAMPLES / "open-fridge.json", "--scene", scene, "--mount", "mobile")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert math.degrees(r["world"]["articulations"]["fridge-door"]["value"]) >= 54.0  # 90 % of the 60° shown
    site = r["notes"]["site"][0]
    assert site["area"] == "fridge-door-handle" and site["turned_deg"] == pytest.approx(-10.0, abs=0.01)
    stance = r["notes"]["stances"][0]
    assert stance["source"] != "none" and stance.get("walk_s", 0) > 0
    assert not any("fridge_door" in h["contacts"] for h in r["world"]["hands"].values())  # let go
