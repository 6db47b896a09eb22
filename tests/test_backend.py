"""The MuJoCo backend behind the backend protocol: state, control, contact, images."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_bt.backend import Backend, hand_closure
from plugins import mujoco_backend
from plugins.mujoco_backend import MujocoBackend


@pytest.fixture(scope="module")
def backend():
    b = MujocoBackend(seed=0, randomize=True)
    yield b
    b.close()


def test_registers_through_the_hook():
    got = {}
    mujoco_backend.lfo_bt_register_backends(lambda name, factory: got.setdefault(name, factory))
    assert set(got) == {"mujoco"}
    assert got["mujoco"] is mujoco_backend.make_backend


def test_world_state_after_reset(backend):
    assert isinstance(backend, Backend)
    w = backend.reset(seed=5, randomize=True)
    assert w.time == 0.0
    assert set(w.objects) == {"cup", "sponge"} and set(w.articulations) == {"fridge-door", "drawer"}
    cup = w.objects["cup"]
    assert backend.environment.area("table-top").contains(cup.position)
    assert cup.tilt < math.radians(1) and np.linalg.norm(cup.linear_velocity) < 1e-3
    assert abs(np.linalg.norm(cup.quaternion) - 1) < 1e-9
    assert w.articulations["fridge-door"].value == pytest.approx(0.0, abs=1e-3)
    assert w.articulations["drawer"].range == (0.0, 0.2)
    assert not w.hands["left"].bodies and not w.hands["right"].bodies
    assert len(backend.joint_names()) == 31


def test_objects_report_what_they_rest_on(backend):
    w = backend.reset(seed=2, randomize=True)
    cup = w.object_contacts["cup"]
    assert set(cup) == {"table"}
    assert sum(cup.values()) == pytest.approx(0.15 * 9.81, rel=0.05)  # the cup's weight
    assert set(w.object_contacts["sponge"]) == {"table"}


def test_reset_is_reproducible_and_seeds_differ(backend):
    a = backend.reset(seed=7, randomize=True).objects["cup"].position
    b = backend.reset(seed=7, randomize=True).objects["cup"].position
    c = backend.reset(seed=8, randomize=True).objects["cup"].position
    np.testing.assert_allclose(a, b)
    assert np.linalg.norm(a - c) > 1e-3


def test_objects_stay_put_without_contact(backend):
    w0 = backend.reset(seed=1, randomize=True)
    w1 = backend.wait(2.0)
    assert w1.time == pytest.approx(2.0, abs=1e-6)
    for name in ("cup", "sponge"):
        assert np.linalg.norm(w1.objects[name].position - w0.objects[name].position) < 1e-3
    assert abs(w1.articulations["drawer"].value) < 1e-4


def test_joint_targets_are_tracked_and_held(backend):
    backend.reset()
    backend.set_joint_targets({"right_elbow_joint": 0.6, "waist_yaw_joint": 0.1})
    w = backend.wait(1.5)
    assert w.joint_positions["right_elbow_joint"] == pytest.approx(0.6, abs=0.02)
    assert w.joint_positions["waist_yaw_joint"] == pytest.approx(0.1, abs=0.01)
    assert w.joint_targets["right_elbow_joint"] == pytest.approx(0.6)
    with pytest.raises(KeyError, match="no actuated joint"):
        backend.set_joint_targets({"left_knee_joint": 0.0})


def test_hand_closes_and_opens(backend):
    backend.reset()
    backend.set_hand("right", "closed")
    w = backend.wait(1.0)
    assert w.joint_positions["right_hand_index_1_joint"] > 1.2
    assert w.joint_positions["right_hand_thumb_2_joint"] < -1.0
    backend.set_hand("left", 1.0)
    w = backend.wait(1.0)
    assert w.joint_positions["left_hand_index_1_joint"] < -1.2  # mirrored
    backend.set_hand("right", "open")
    w = backend.wait(1.0)
    assert abs(w.joint_positions["right_hand_index_1_joint"]) < 0.1
    with pytest.raises(ValueError):
        hand_closure("fist")


def test_contact_is_reported_with_force_and_bodies(backend):
    """Lower the left forearm (elbow +0.6 rad) onto the nominal table: the fingers land on
    the cup (and the table top), the backend reports them with forces, and the cup —
    pushed by contact only — moves."""
    w0 = backend.reset()
    assert not w0.hands["left"].bodies
    backend.set_joint_targets({"left_elbow_joint": 0.6})
    w = backend.wait(1.0)
    h = w.hands["left"]
    assert "cup" in h.bodies and h.bodies <= {"cup", "sponge", "table"}
    assert h.force > 1.0 and h.force == pytest.approx(sum(h.force_by_body.values()))
    assert h.force_by_body["cup"] > 0.1
    assert not w.hands["right"].bodies
    moved = np.linalg.norm(w.objects["cup"].position - w0.objects["cup"].position)
    turned = 2 * math.acos(min(1.0, abs(float(np.dot(w.objects["cup"].quaternion, w0.objects["cup"].quaternion)))))
    assert moved > 3e-4 or turned > math.radians(0.5)
    # the untouched drawer and door did not move at all
    assert abs(w.articulations["drawer"].value) < 1e-5 and abs(w.articulations["fridge-door"].value) < 1e-4


def test_png_and_mp4(backend, tmp_path):
    backend.reset()
    png = backend.render(tmp_path / "a.png", width=160, height=120)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and (tmp_path / "a.png").stat().st_size == len(png)
    backend.start_recording(tmp_path / "v.mp4", fps=10, width=160, height=120)
    backend.set_hand("right", 1.0)
    backend.wait(0.5)
    path = backend.stop_recording()
    assert path == tmp_path / "v.mp4" and path.stat().st_size > 1000
    assert backend.stop_recording() is None


def test_a_backend_without_visuals_has_the_same_physics_and_refuses_to_render(backend):
    """``visuals=False`` (``lfo-bt run`` without --video or --viewer) leaves out the robot's
    visual meshes, nearly all of a build's compile time: the same motion, to the last bit,
    the same contacts, and a clear refusal to render instead of a robot drawn without a body."""
    bare = MujocoBackend(seed=0, randomize=True, visuals=False)
    try:
        assert bare.model.ngeom < backend.model.ngeom and bare.model.nmesh == 0 < backend.model.nmesh
        runs = []
        for b in (backend, bare):
            b.reset(seed=4, randomize=True)
            b.set_joint_targets({"right_elbow_joint": 0.2, "right_shoulder_pitch_joint": -0.9, "waist_yaw_joint": -0.3})
            b.set_hand("right", 1.0)
            w = b.wait(1.0)
            runs.append((b.data.qpos.copy(), sorted((k, tuple(sorted(h.bodies))) for k, h in w.hands.items())))
        assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1] == runs[1][1]
        with pytest.raises(RuntimeError, match="without the robot's visual meshes"):
            bare.render()
    finally:
        bare.close()
