"""The G1 kinematic model: mesh-free loading, joints, limits, frames, posture points."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("placo")

from lfo_bt.model.posture import Direction  # noqa: E402
from lfo_bt.motion.kinematics import (  # noqa: E402
    ARM_JOINTS,
    CONTROLLED_JOINTS,
    HAND_JOINTS,
    PALM_FRAME,
    WAIST_JOINTS,
    joint_limits,
    limits_arrays,
    load_kinematics,
    pose_matrix,
)


from robots.g1.urdf import find_g1_urdf, kinematics_urdf  # noqa: E402


def test_slim_urdf_has_no_meshes_no_legs_but_primitive_colliders():
    assert find_g1_urdf().is_file()
    text = kinematics_urdf().read_text()
    assert "<mesh" not in text and "<visual" not in text
    assert "knee" not in text and "ankle" not in text
    assert "<box" in text and "<cylinder" in text
    assert (kinematics_urdf().parent / "collisions.json").is_file()


def test_joint_sets():
    kin = load_kinematics()
    assert len(CONTROLLED_JOINTS) == 17 and len(set(CONTROLLED_JOINTS)) == 17
    assert set(CONTROLLED_JOINTS) | set(HAND_JOINTS["right"]) | set(HAND_JOINTS["left"]) == set(kin.joint_names)
    assert CONTROLLED_JOINTS[:3] == WAIST_JOINTS
    assert all(len(ARM_JOINTS[s]) == 7 for s in ("right", "left"))


def test_limits_come_from_urdf_and_caps():
    lim = joint_limits()
    el = lim["right_elbow_joint"]
    assert (el.lower, el.upper) == pytest.approx((-1.0472, 2.0944))
    assert el.velocity_urdf == pytest.approx(37.0) and el.velocity <= 2.0 and el.effort == pytest.approx(25.0)
    assert lim["waist_roll_joint"].upper == pytest.approx(0.52)
    for v in lim.values():
        assert v.lower < v.upper and 0 < v.velocity <= v.velocity_urdf and v.acceleration > 0 and v.jerk > 0
    arr = limits_arrays()
    assert arr["velocity"].shape == (17,)
    with pytest.raises(KeyError, match="unknown joint"):
        joint_limits(["left_tail_joint"])


def test_frames_at_zero_pose_and_base_pose():
    kin = load_kinematics()
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    kin.set_q(np.zeros(17))
    for side, sign in (("right", -1), ("left", 1)):
        T = kin.T_world_frame(PALM_FRAME[side])
        np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-3)  # palm has world axes at zero (±0.2 mrad)
        assert T[0, 3] > 0.2 and sign * T[1, 3] > 0.1 and T[2, 3] == pytest.approx(0.793 + 0.095, abs=0.01)
        # elbow bent 90°: upper arm straight down, forearm forward
        assert kin.posture_codes(side) == (Direction("place-low"), Direction("forward-middle"))
    # turning the base turns every frame with it
    yaw = pose_matrix([0.1, 0.2, 0.793], [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    p0 = kin.T_world_frame("right_hand_palm_link")[:3, 3] - np.array([0, 0, 0.793])
    kin.set_T_world_base(yaw)
    p1 = kin.T_world_frame("right_hand_palm_link")[:3, 3]
    np.testing.assert_allclose(p1, [0.1 - p0[1], 0.2 + p0[0], 0.793 + p0[2]], atol=1e-9)
    # posture codes live in the torso frame: unchanged by the base yaw
    assert kin.posture_codes("right") == (Direction("place-low"), Direction("forward-middle"))


def test_joint_motion_changes_the_right_segment():
    kin = load_kinematics()
    kin.set_q(np.zeros(17))
    kin.set_q({"right_shoulder_pitch_joint": -np.pi / 2})  # arm raised forward
    up, fore = kin.posture_codes("right")
    assert up == Direction("forward-middle") and fore == Direction("place-high")
    assert kin.posture_codes("left") == (Direction("place-low"), Direction("forward-middle"))
    with pytest.raises(KeyError, match="unknown frame"):
        kin.T_world_frame("nose")


def test_collision_distance_reports_penetration():
    kin = load_kinematics()
    kin.set_q(np.zeros(17))
    assert kin.self_collision_distance() > 0.01
    kin.set_q({"right_shoulder_roll_joint": 0.8, "right_elbow_joint": 0.0})  # swing the arm into the torso
    assert kin.self_collision_distance() < 0.0


def test_models_are_reused_with_their_initial_state():
    """placo never frees a RobotWrapper (2+ MB each), so a model dropped by one run is handed
    to the next, reset: the soak (benchmarks/bench_soak.py) must not grow per episode."""
    import gc

    from lfo_bt.motion.kinematics import _WRAPPERS

    kin = load_kinematics()
    q0 = kin.q().copy()
    lo, hi = kin.robot.get_joint_limits("right_elbow_joint")
    kin.set_q({"right_elbow_joint": 0.9})
    kin.robot.set_joint_limits("right_elbow_joint", 0.0, 0.1)
    del kin
    gc.collect()
    created = _WRAPPERS.created
    for _ in range(5):
        kin = load_kinematics()
        assert np.allclose(kin.q(), q0)
        assert tuple(kin.robot.get_joint_limits("right_elbow_joint")) == pytest.approx((lo, hi))
        del kin
        gc.collect()
    assert _WRAPPERS.created == created
    a, b = load_kinematics(), load_kinematics()  # two users at once get two models
    assert a.robot is not b.robot
