"""The fake backend keeps the Backend protocol and its documented contact rules, and a whole
task model runs on it end to end — without physics, in about a second."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from PIL import Image

from conftest import EXAMPLES
from lfo_bt.backend import Backend
from lfo_bt.cli import main
from lfo_bt.decoder import execute
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, HAND_JOINTS, load_kinematics, pose_matrix
from lfo_bt.testing import FakeBackend
from lfo_bt.testing.fake_backend import GRAVITY_M_S2, GRIP_FORCE_N, HANDLE_SLIP_M, OBJECT_MASS_KG, SURFACE_STIFFNESS_N_PER_M

REST_M = 0.045  #: the bench cup's centre above its pad [m]
MOUNT = (0.0, 0.0, 0.793)


def _zero_pose_palm(side: str) -> np.ndarray:
    kin = load_kinematics(with_collisions=False)
    kin.set_T_world_base(pose_matrix(MOUNT))
    kin.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    return kin.T_world_frame(f"{side}_hand_palm_link")


@pytest.fixture(scope="module")
def bench() -> EnvironmentModel:
    """A made-up scene built round the arms' zero pose: a cup on a pad in the right hand's
    pinch, a door handle in the left's (hinge 0.3 m ahead of it), a drawer further away."""
    T_r, T_l = _zero_pose_palm("right"), _zero_pose_palm("left")
    cup = T_r[:3, :3] @ np.asarray(GRASP_POINT_CUP["right"]) + T_r[:3, 3]
    bar = T_l[:3, :3] @ np.asarray(GRASP_POINT_BAR["left"]) + T_l[:3, 3]
    pad_top = cup[2] - REST_M
    return EnvironmentModel.model_validate({
        "scene": "bench",
        "robot": {"base_position": MOUNT},
        "areas": [
            {"name": "pad", "center": [cup[0], cup[1], pad_top + 0.05], "size": [0.2, 0.2, 0.1]},
            {"name": "door-handle", "center": bar.tolist(), "size": [0.03, 0.03, 0.2]},
            {"name": "drawer-handle", "center": [0.5, -0.5, 0.8], "size": [0.03, 0.03, 0.1]},
        ],
        "objects": [{"name": "cup", "area": "pad", "body": "cup", "position": cup.tolist()}],
        "articulations": [
            {"name": "door", "kind": "revolute", "joint": "door_hinge", "handle_area": "door-handle",
             "axis": [0, 0, 1], "anchor": [bar[0] + 0.3, bar[1], bar[2]], "range": [0.0, 1.5]},
            {"name": "drawer", "kind": "prismatic", "joint": "drawer_slide", "handle_area": "drawer-handle",
             "axis": [-1, 0, 0], "anchor": [0.5, -0.5, 0.8], "range": [0, 0.3]},
        ],
    })


def _close(b: FakeBackend, side: str, seconds: float = 0.5):
    b.set_hand(side, "closed")
    return b.wait(seconds)


def _settle(b: FakeBackend, targets: dict[str, float], seconds: float = 0.5):
    b.set_joint_targets(targets)
    return b.wait(seconds)


def test_it_is_a_backend_with_a_picture_and_no_video(bench, tmp_path):
    b = FakeBackend(bench)
    assert isinstance(b, Backend)
    assert set(CONTROLLED_JOINTS) | set(HAND_JOINTS["left"]) | set(HAND_JOINTS["right"]) == set(b.joint_names())
    png = b.render(tmp_path / "x.png", width=160, height=120)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and (tmp_path / "x.png").read_bytes() == png
    assert Image.open(io.BytesIO(png)).size == (160, 120)
    b.start_recording(tmp_path / "v.mp4")
    b.step(3)
    assert b.stop_recording() is None and not (tmp_path / "v.mp4").exists()
    with pytest.raises(KeyError, match="no actuated joint 'knee'"):
        b.set_joint_targets({"knee": 0.1})


def test_joints_lag_their_targets_and_palms_follow_forward_kinematics(bench):
    b = FakeBackend(bench, joint_lag_s=0.02)
    j = "right_elbow_joint"
    w = b.step()
    b.set_joint_targets({j: 0.5})
    w = b.step()
    alpha = 1 - math.exp(-b.dt / 0.02)
    assert w.joint_positions[j] == pytest.approx(0.5 * alpha)
    assert w.joint_velocities[j] == pytest.approx(0.5 * alpha / b.dt)
    assert w.joint_targets[j] == 0.5
    w = b.wait(0.5)
    assert w.joint_positions[j] == pytest.approx(0.5, abs=1e-6)
    kin = load_kinematics(with_collisions=False)
    kin.set_T_world_base(pose_matrix(MOUNT))
    kin.set_q(w.q(CONTROLLED_JOINTS))
    np.testing.assert_allclose(w.palms["right"], kin.T_world_frame("right_hand_palm_link"), atol=1e-9)
    b.set_joint_targets({j: 99.0})  # held at the URDF limit
    assert b.step().joint_targets[j] < 3.0
    immediate = FakeBackend(bench, joint_lag_s=0.0)
    immediate.set_joint_targets({j: 0.3})
    assert immediate.step().joint_positions[j] == pytest.approx(0.3)


def test_a_closing_hand_grips_what_is_in_its_pinch_and_carries_it(bench):
    b = FakeBackend(bench)
    w = b.world()
    assert w.object_contacts["cup"] == {"pad": pytest.approx(OBJECT_MASS_KG * 9.81)}  # resting: its weight
    w = _close(b, "right")
    h = w.hands["right"]
    assert h.thumb_and_finger("cup") and h.force_by_body["cup"] == pytest.approx(GRIP_FORCE_N)
    assert all(abs(w.joint_velocities[j]) < 1e-9 for j in HAND_JOINTS["right"])  # stalled on the cup
    assert w.hands["left"].bodies == frozenset()  # nothing in the left hand's pinch closes it
    p_palm = np.linalg.inv(w.palms["right"]) @ np.append(w.objects["cup"].position, 1.0)
    w = _settle(b, {"right_shoulder_pitch_joint": -0.4})  # raise the arm: the cup comes along
    np.testing.assert_allclose(w.palms["right"] @ p_palm, np.append(w.objects["cup"].position, 1.0), atol=1e-9)
    assert w.objects["cup"].position[2] > bench.objects[0].position[2] + 0.05
    assert w.objects["cup"].tilt > 0.3  # it turned with the hand
    assert w.object_contacts["cup"] == {}


def test_opening_drops_the_object_onto_the_surface_below(bench):
    b = FakeBackend(bench)
    _close(b, "right")
    _settle(b, {"right_shoulder_pitch_joint": -0.1})
    z_air = b.world().objects["cup"].position[2]
    b.set_hand("right", "open")
    falling = [b.step() for _ in range(40)]
    assert not falling[-1].hands["right"].bodies
    assert any(w.objects["cup"].linear_velocity[2] < -0.2 for w in falling)  # it fell, it did not jump
    w = b.wait(0.5)
    pad_top = bench.area("pad").center[2] - 0.05
    assert z_air > pad_top + REST_M + 0.005
    assert w.objects["cup"].position[2] == pytest.approx(pad_top + REST_M)
    assert w.objects["cup"].tilt == pytest.approx(0.0, abs=1e-9)  # landed a little tilted: it settled upright
    assert np.all(w.objects["cup"].linear_velocity == 0)


def test_pressing_a_held_object_into_its_surface_is_a_spring(bench):
    b = FakeBackend(bench)
    w0 = _close(b, "right")
    p_palm = np.linalg.inv(w0.palms["right"]) @ np.append(w0.objects["cup"].position, 1.0)
    z_rest = w0.objects["cup"].position[2]
    for q in (0.05, -0.05):  # whichever way of the shoulder lowers the hand
        w = _settle(b, {"right_shoulder_pitch_joint": q})
        free_z = (w.palms["right"] @ p_palm)[2]
        if free_z < z_rest:
            break
    depth = z_rest - free_z
    assert depth > 0.005
    assert w.objects["cup"].position[2] == pytest.approx(z_rest)  # stopped on the pad
    weight = OBJECT_MASS_KG * GRAVITY_M_S2  # the pad bears the cup's weight too
    assert w.object_contacts["cup"]["pad"] == pytest.approx(SURFACE_STIFFNESS_N_PER_M * depth + weight)
    assert w.hands["right"].net_force_by_body["cup"] == pytest.approx([0.0, 0.0, -SURFACE_STIFFNESS_N_PER_M * depth])  # the hand pushes down
    assert w.hands["right"].thumb_and_finger("cup")


def test_a_held_handle_drives_its_joint_and_a_locked_one_slips_off(bench):
    door = bench.articulation("door")
    o, a = np.asarray(door.anchor), np.asarray(door.axis)
    pinch = np.append(GRASP_POINT_BAR["left"], 1.0)  # where the bar sits in the left hand's pinch
    for q in (0.4, -0.4):  # whichever way of the shoulder swings the hand about the hinge toward open
        b = FakeBackend(bench)
        w = _close(b, "left")
        assert w.hands["left"].thumb_and_finger("door")
        p0 = (w.palms["left"] @ pinch)[:3]
        w = _settle(b, {"left_shoulder_yaw_joint": q})
        u, v = p0 - o, (w.palms["left"] @ pinch)[:3] - o
        u, v = u - a * (u @ a), v - a * (v @ a)
        swept = math.atan2(float(a @ np.cross(u, v)), float(u @ v))  # the pinch's angle about the hinge
        if swept > 0:
            break
    assert swept > 0.05
    assert w.articulations["door"].value == pytest.approx(swept, abs=1e-6)
    assert w.hands["left"].thumb_and_finger("door")
    locked = FakeBackend(bench)
    locked.lock("door")
    _close(locked, "left")
    traces = []
    for k in range(1, 101):  # the same swing, ramped
        locked.set_joint_targets({"left_shoulder_yaw_joint": q * k / 50})
        w = locked.step()
        traces.append((w.articulations["door"].value, bool(w.hands["left"].bodies)))
    assert all(v == 0.0 for v, _ in traces)
    assert traces[0][1] and not traces[-1][1]  # held, then the hand slipped off the locked door
    assert np.linalg.norm(w.palms["left"][:3, 3] - p0) > HANDLE_SLIP_M


def test_hooks_miss_remove_and_knock_out(bench):
    b = FakeBackend(bench)
    b.miss_next_grasp("right")
    w = _close(b, "right")
    assert not w.hands["right"].bodies and w.hands["right"].closure == 1.0  # closed on air
    b.set_hand("right", "open")
    b.wait(0.3)
    assert _close(b, "right").hands["right"].thumb_and_finger("cup")  # the miss was for one grasp
    _settle(b, {"right_shoulder_pitch_joint": -0.2})
    b.knock_out("right", at_s=b.world().time + 0.1)
    w = b.wait(0.05)
    assert w.hands["right"].bodies
    w = b.wait(0.1)
    assert not w.hands["right"].bodies
    w = b.wait(1.0)
    assert w.objects["cup"].position[2] == pytest.approx(bench.objects[0].position[2])  # back on the pad
    b.remove_object("cup")
    assert "cup" not in b.world().objects
    b.reset()
    w = b.world()
    assert "cup" in w.objects and w.joint_positions["right_shoulder_pitch_joint"] == 0.0 and w.time == 0.0


def test_resets_a_scene_randomizes_an_environment_model_does_not(bench):
    nominal = FakeBackend("kitchen").world().objects["cup"].position
    moved = FakeBackend("kitchen", seed=3, randomize=True)
    assert np.linalg.norm(moved.world().objects["cup"].position - nominal) > 1e-3
    assert moved.environment.object("cup").position == pytest.approx(tuple(moved.world().objects["cup"].position))
    with pytest.raises(ValueError, match="randomize needs a scene"):
        FakeBackend(bench, randomize=True)


def test_the_cup_example_runs_end_to_end_on_the_fake():
    doc = load_task_model(EXAMPLES / "pick-carry-place-cup.json")
    backend = FakeBackend("kitchen")
    ex = execute(doc, backend, display="quiet")
    assert ex.result.outcome == "success", ex.result.reason
    statuses = {n["name"]: n["status"] for n in ex.report["nodes"]}
    assert all(statuses[k] == "SUCCESS" for k in ("grasp", "PC-NC", "NC-NC", "NC-PC", "release"))
    cup = ex.report["world"]["objects"]["cup"]
    assert backend.environment.area("shelf-top").contains(cup["position"]) and cup["tilt_deg"] < 5
    assert backend.holding("left") is None


def test_a_cup_knocked_from_the_hand_fails_the_holding_guard():
    doc = load_task_model(EXAMPLES / "pick-carry-place-cup.json")
    backend = FakeBackend("kitchen")
    knocked: list[float] = []

    def knock(ctx) -> None:  # once the cup is lifted, knock it out
        if not knocked and ctx.held.get("left") == "cup" and ctx.world().objects["cup"].position[2] > 0.81:
            knocked.append(ctx.time())
            backend.knock_out("left", ctx.time())

    ex = execute(doc, backend, display="quiet", on_cycle=knock)
    assert knocked and ex.result.outcome == "failure"
    assert "holding cup: lost" in ex.result.reason
    assert ex.report["world"]["objects"]["cup"]["position"][2] == pytest.approx(0.785, abs=1e-6)  # back on the table


def test_lfo_bt_run_takes_the_fake_backend(tmp_path):
    report = tmp_path / "r.json"
    rc = main(["run", str(EXAMPLES / "open-drawer.json"), "--backend", "fake", "--display", "quiet", "--report", str(report)])
    assert rc == 0
    r = json.loads(report.read_text())
    assert r["outcome"] == "success" and r["world"]["articulations"]["drawer"]["value"] > 0.18


def test_the_pinch_zone_holds_every_grasp_point_of_the_skills():
    from lfo_bt.skills.grasping import FLAT_ALONG_M, FLAT_HELD_ALONG_M, FLAT_NORMAL_OFFSET_M
    from lfo_bt.testing.fake_backend import PINCH_ZONE_M

    for side, sign in (("right", 1.0), ("left", -1.0)):
        flat = (FLAT_ALONG_M, sign * FLAT_NORMAL_OFFSET_M, 0.0)
        held = (FLAT_HELD_ALONG_M, sign * FLAT_NORMAL_OFFSET_M, 0.0)  # after the advance while closing
        for p in (GRASP_POINT_CUP[side], GRASP_POINT_BAR[side], flat, held):
            x, y, z = p
            (x0, x1), (y0, y1), (z0, z1) = PINCH_ZONE_M
            assert x0 <= x <= x1 and y0 <= sign * y <= y1 and z0 <= z <= z1, (side, p)


def test_tick_drives_py_trees_own_doubles_and_gives_up_on_a_runaway(bench):
    import py_trees
    from py_trees.common import Status

    from lfo_bt.decoder.context import DecoderContext
    from lfo_bt.testing import tick

    ctx = DecoderContext(FakeBackend(bench))
    t0 = ctx.time()
    log = tick(py_trees.behaviours.TickCounter("three", 3, Status.SUCCESS), ctx)
    assert log.statuses == [Status.RUNNING] * 3 + [Status.SUCCESS] and log.runs_then(Status.SUCCESS, at_least=3)
    assert log.times[-1] - t0 == pytest.approx(4 * ctx.dt)  # one control period per tick
    queue = py_trees.behaviours.StatusQueue("q", [Status.RUNNING, Status.FAILURE], eventually=None)
    assert tick(queue, ctx).statuses == [Status.RUNNING, Status.FAILURE]
    forever = py_trees.behaviours.Running("forever")
    log = tick(forever, ctx, max_time_s=0.1)
    assert log.final == Status.INVALID and forever.status == Status.INVALID
    assert log.running_ticks == pytest.approx(0.1 / ctx.dt, abs=2) and not log.runs_then(Status.SUCCESS)
