"""The G1 description package: registered as a plugin, one source for kinematics and MuJoCo."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from lfo_bt.errors import UnknownPlugin
from lfo_bt.plugins import make_plugin_manager
from lfo_bt.robot import get_robot

ROOT = Path(__file__).resolve().parents[1]


def test_g1_is_found_through_the_entry_point_and_the_registry():
    g1 = get_robot("g1")
    assert g1.name == "g1" and len(g1.controlled_joints) == 17
    assert make_plugin_manager().robot("g1") is g1
    with pytest.raises(UnknownPlugin, match="unknown robot 'r2d2'"):
        get_robot("r2d2")


def test_the_engine_imports_no_robot_package():
    offenders = []
    for py in (ROOT / "lfo_bt").rglob("*.py"):
        for node in ast.walk(ast.parse(py.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{py.relative_to(ROOT)}: {n}" for n in names if n.split(".")[0] == "robots"]
    assert not offenders, offenders


def test_mobile_kinematics_has_the_planar_base_under_the_pelvis():
    pytest.importorskip("placo")
    from lfo_bt.motion.kinematics import load_kinematics, pose_matrix

    kin = load_kinematics(mount="mobile", with_collisions=False)
    assert kin.base_joints == ("base_x", "base_y", "base_yaw")
    kin.set_T_world_base(pose_matrix([0.1, 0.2, 0.793], [np.cos(0.25), 0, 0, np.sin(0.25)]))  # mount turned 0.5 rad
    p0 = kin.T_world_frame("pelvis")[:3, 3].copy()
    kin.set_base_q([0.3, 0.0, 0.4])
    T = kin.T_world_frame("pelvis")
    # the forward slide runs along the mount's x, the turn is about the vertical
    assert T[:3, 3] == pytest.approx(p0 + 0.3 * np.array([np.cos(0.5), np.sin(0.5), 0.0]), abs=1e-9)
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(0.9, abs=1e-9)
    assert kin.T_world_pelvis() == pytest.approx(T, abs=1e-9)


@pytest.mark.sim
def test_mujoco_and_placo_agree_on_the_mobile_base():
    pytest.importorskip("placo")
    import mujoco

    from lfo_bt.motion.kinematics import load_kinematics, pose_matrix
    from robots.g1 import build_g1_spec

    quat = (np.cos(0.2), 0.0, 0.0, np.sin(0.2))
    model = build_g1_spec((0.05, -0.1, 0.793), quat, mount="mobile").compile()
    data = mujoco.MjData(model)
    base = {"base_x": 0.2, "base_y": -0.15, "base_yaw": 0.3, "right_elbow_joint": 0.7}
    for n, v in base.items():
        data.qpos[model.jnt_qposadr[model.joint(n).id]] = v
    mujoco.mj_kinematics(model, data)
    kin = load_kinematics(mount="mobile", with_collisions=False)
    kin.set_T_world_base(pose_matrix((0.05, -0.1, 0.793), quat))
    kin.set_q(base)
    for body in ("pelvis", "right_hand_palm_link", "torso_link"):
        T = kin.T_world_frame(body)
        assert data.xpos[model.body(body).id] == pytest.approx(T[:3, 3], abs=1e-6)
        assert data.xmat[model.body(body).id].reshape(3, 3) == pytest.approx(T[:3, :3], abs=1e-6)
    # every base joint has its force-limited actuator
    for n in ("base_x", "base_y", "base_yaw"):
        a = model.actuator(n.replace("_joint", ""))
        assert model.actuator_forcerange[a.id][1] > 0
