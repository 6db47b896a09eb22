"""The kitchen scene: robot assembly, layout ↔ environment model, saved MJCF, PNG."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from lfo_bt.cli import main
from lfo_bt.errors import BadInput
from lfo_bt.scene import get_scene, load_environment
from scenes.g1 import ARM_JOINTS, HAND_JOINTS, WAIST_JOINTS, build_g1_spec
from scenes.kitchen.layout import ENVIRONMENT_JSON, environment_json, environment_model, nominal_layout, sample_layout


@pytest.fixture(scope="module")
def kitchen():
    return get_scene("kitchen").build()


def test_robot_keeps_palms_and_head_and_drops_legs():
    m = build_g1_spec().compile()
    names = {m.body(i).name for i in range(m.nbody)}
    assert {"pelvis", "torso_link", "head_link", "left_hand_palm_link", "right_hand_palm_link"} <= names
    assert not any("hip" in n or "knee" in n or "ankle" in n for n in names)
    joints = {m.joint(i).name for i in range(m.njnt)}
    assert joints == set(WAIST_JOINTS) | {j for s in ("left", "right") for j in ARM_JOINTS[s] + HAND_JOINTS[s]}
    assert m.nu == len(joints)  # one position actuator per joint
    robot = [i for i in range(1, m.nbody)]
    assert np.all(m.body_gravcomp[robot] == 1.0)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    # robots/g1/NOTES.md gains: shoulder kp 200, finger kp 3 with 1.4 N m limit
    a = m.actuator("right_shoulder_pitch")
    assert a.gainprm[0] == pytest.approx(200.0) and a.forcerange[1] == pytest.approx(25.0)
    f = m.actuator("right_hand_index_1")
    assert f.gainprm[0] == pytest.approx(3.0) and f.forcerange[1] == pytest.approx(1.4)


def test_pelvis_sits_where_the_environment_model_says(kitchen):
    d = mujoco.MjData(kitchen.model)
    mujoco.mj_forward(kitchen.model, d)
    np.testing.assert_allclose(d.body("pelvis").xpos, kitchen.environment.robot.base_position, atol=1e-9)


def test_environment_json_is_the_nominal_layout():
    assert ENVIRONMENT_JSON.read_text() == environment_json(), "run python -m scenes.kitchen.layout"
    env = load_environment("kitchen")
    assert env == environment_model(nominal_layout())
    for name in ("table-top", "shelf-top", "fridge-door-handle", "drawer-handle", "wipe-area"):
        env.area(name)
    assert env.object("cup").attributes["color"] == "red"


def test_areas_match_the_compiled_geometry(kitchen):
    m, env = kitchen.model, kitchen.environment
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)

    def top(geom: str) -> float:
        return float(d.geom(geom).xpos[2] + m.geom(geom).size[2])

    table, shelf = env.area("table-top"), env.area("shelf-top")
    assert top("table_top") == pytest.approx(table.center[2] - table.size[2] / 2)
    assert top("shelf_top") == pytest.approx(shelf.center[2] - shelf.size[2] / 2)
    assert table.contains(d.body("cup").xpos)
    assert env.area("fridge-door-handle").contains(d.geom("fridge_door_handle").xpos)
    assert env.area("drawer-handle").contains(d.geom("drawer_handle").xpos)
    # joint limits are the closed and open stops of the environment model
    for art in env.articulations:
        np.testing.assert_allclose(m.joint(art.joint).range, art.range, atol=1e-5)
    assert m.neq == 0  # nothing welded


def test_randomization_is_seeded_and_stays_in_the_areas():
    a, b, c = sample_layout(3, True), sample_layout(3, True), sample_layout(4, True)
    assert a == b and a != c
    for seed in range(20):  # a fixed stand's variation: what it was before issue 13
        lay = sample_layout(seed, True, "stand")
        env = environment_model(lay)
        assert env.area("table-top").contains(lay.cup_position())
        assert env.area("wipe-area").contains(lay.sponge_position(), margin=0.03)
        assert max(abs(v) for v in lay.cabinet_offset + lay.table_offset + lay.shelf_offset) <= 0.01


def test_the_kitchens_variation_moves_and_turns_furniture_the_robot_and_the_cup_within_bounds():
    import math

    from scenes.kitchen.layout import KITCHEN, layout_problems

    seen = {"furniture_m": 0.0, "furniture_rad": 0.0, "robot_m": 0.0, "robot_rad": 0.0}
    for seed in range(60):
        lay = sample_layout(seed, True, "kitchen")
        assert layout_problems(lay) == []  # nothing through anything, the cup clear of the shelf
        env = environment_model(lay)
        assert env.area("table-top").contains(lay.cup_position())
        assert not env.area("shelf-top").contains((*lay.cup_xy, env.area("shelf-top").center[2]))
        offs = [lay.table_offset, lay.shelf_offset, lay.cabinet_offset, lay.fridge_offset]
        yaws = [lay.table_yaw, lay.shelf_yaw, lay.cabinet_yaw, lay.fridge_yaw]
        assert max(abs(v) for o in offs for v in o[:2]) <= KITCHEN.furniture_m
        assert max(abs(y) for y in yaws) <= KITCHEN.furniture_rad
        assert max(abs(v) for v in lay.robot_start[:2]) <= KITCHEN.robot_m and abs(lay.robot_start[2]) <= KITCHEN.robot_rad
        assert 0.1 - 1e-9 <= lay.door_frictionloss <= 0.4 + 1e-9  # ×0.5–2 of 0.2 N m
        assert abs(lay.cup_radius / 0.028 - 1) <= 0.15 + 1e-9 and abs(lay.cup_height / 0.09 - 1) <= 0.15 + 1e-9
        # the areas turn with their furniture: the drawer opens out of its turned cabinet
        drawer = env.articulation("drawer")
        assert drawer.axis[0] == pytest.approx(-math.cos(lay.cabinet_yaw), abs=1e-6)
        assert env.area("drawer-handle").yaw == pytest.approx(lay.cabinet_yaw, abs=1e-6)
        seen = {"furniture_m": max(seen["furniture_m"], max(abs(v) for o in offs for v in o[:2])),
                "furniture_rad": max(seen["furniture_rad"], max(abs(y) for y in yaws)),
                "robot_m": max(seen["robot_m"], max(abs(v) for v in lay.robot_start[:2])),
                "robot_rad": max(seen["robot_rad"], abs(lay.robot_start[2]))}
    # the draws reach near their bounds (not a variation that quietly shrank)
    assert seen["furniture_m"] > 0.07 and seen["furniture_rad"] > math.radians(8.5)
    assert seen["robot_m"] > 0.08 and seen["robot_rad"] > math.radians(12)


def test_a_reset_places_and_turns_the_furniture_as_a_fresh_build_does():
    import mujoco

    from scenes.kitchen import KitchenScene

    scene = KitchenScene()
    fresh = scene.build(5, True, mount="mobile").model
    other = scene.build(9, True, mount="mobile").model
    scene.reset(other, mujoco.MjData(other), 5, True)
    for f in ("body_pos", "body_quat", "body_inertia", "geom_size", "geom_pos", "geom_aabb", "dof_frictionloss", "qpos0"):
        np.testing.assert_allclose(getattr(other, f), getattr(fresh, f), atol=1e-9, err_msg=f)


def test_unknown_scene_is_bad_input(capsys):
    with pytest.raises(BadInput):
        get_scene("garage")
    assert main(["scene", "garage"]) == 2
    assert "garage" in capsys.readouterr().err


def test_saved_mjcf_loads_in_plain_mujoco_and_png_is_not_blank(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # mesh paths must not depend on the working directory
    xml, png = tmp_path / "k.xml", tmp_path / "k.png"
    assert main(["scene", "kitchen", "--save", str(xml), "--png", str(png), "--size", "320x240", "--seed", "2", "--randomize"]) == 0
    m = mujoco.MjModel.from_xml_path(str(xml))
    assert m.nu == 31 + 3 and m.joint("base_yaw").id > 0  # the default mobile mount: 31 robot actuators and the base
    assert m.body("cup").id > 0 and m.joint("fridge_door_hinge").id > 0
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, 10)
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(float)
    assert img.shape == (240, 320, 3)
    assert img.std() > 20  # not a blank frame
    assert len(np.unique(img.reshape(-1, 3)[:, 0])) > 50


@pytest.mark.sim
def test_a_reset_backend_is_a_fresh_build_of_the_same_seed():
    """Eval workers reset one backend per episode while `lfo-bt run --seed S` builds afresh:
    the same seed must give the same physics, bit for bit (mj_setConst after moving bodies)."""
    from plugins.mujoco_backend import MujocoBackend

    fresh = MujocoBackend("kitchen", seed=3, randomize=True)
    reused = MujocoBackend("kitchen", seed=0, randomize=True)
    reused.reset(seed=3, randomize=True)
    for be in (fresh, reused):
        be.set_joint_targets({"right_elbow_joint": 0.5})
        be.advance(50)
    assert np.array_equal(fresh.data.qpos, reused.data.qpos)
    assert np.array_equal(fresh.model.body_pos, reused.model.body_pos)
