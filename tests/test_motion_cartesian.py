"""Cartesian pose interpolation and the full pipeline: Cartesian path → IK → toppra."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_bt.motion.cartesian import interpolate_poses, offset_pose, slerp_rotation
from lfo_bt.motion.kinematics import pose_matrix


def _rz(a: float) -> np.ndarray:
    return pose_matrix([0, 0, 0], [math.cos(a / 2), 0, 0, math.sin(a / 2)])[:3, :3]


def test_interpolation_is_straight_and_bounded():
    T_a = pose_matrix([0.3, -0.2, 0.9])
    T_b = np.eye(4)
    T_b[:3, :3] = _rz(1.0)
    T_b[:3, 3] = [0.4, -0.1, 1.0]
    poses = interpolate_poses(T_a, T_b, max_step_m=0.01, max_step_rad=math.radians(5))
    np.testing.assert_allclose(poses[0], T_a, atol=1e-12)
    np.testing.assert_allclose(poses[-1], T_b, atol=1e-12)
    P = np.array([T[:3, 3] for T in poses])
    steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    assert steps.max() <= 0.01 + 1e-12
    # on the segment: distance from the line is zero
    d = T_b[:3, 3] - T_a[:3, 3]
    off = np.cross(P - T_a[:3, 3], d / np.linalg.norm(d))
    assert np.abs(off).max() < 1e-12
    # rotation steps bounded and monotonic about z
    yaws = [math.atan2(T[1, 0], T[0, 0]) for T in poses]
    assert np.all(np.diff(yaws) > 0) and np.diff(yaws).max() <= math.radians(5) + 1e-9


def test_slerp_halfway_and_offset():
    R = slerp_rotation(np.eye(3), _rz(math.pi * 0.9), 0.5)
    np.testing.assert_allclose(R, _rz(math.pi * 0.45), atol=1e-12)
    T = np.eye(4)
    T[:3, :3] = _rz(math.pi / 2)
    np.testing.assert_allclose(offset_pose(T, (-0.08, 0, 0))[:3, 3], [0, -0.08, 0], atol=1e-12)


def test_cartesian_approach_pipeline_keeps_hand_on_line():
    """Pre-grasp → grasp along the fingers: IK per waypoint, toppra timing, and the timed
    trajectory's hand (by FK at 100 Hz) never leaves the straight approach line by > 2 mm."""
    pytest.importorskip("placo")
    pytest.importorskip("toppra")
    from lfo_bt.motion.ik import GRASP_POINT_CUP, HandTarget, PostureTarget, WholeBodyIK
    from lfo_bt.motion.timing import time_parameterize

    ik = WholeBodyIK(pose_matrix([0.0, 0.0, 0.793]))
    tool = GRASP_POINT_CUP["right"]
    T_grasp = pose_matrix([0.36, -0.18, 0.84])
    T_pre = offset_pose(T_grasp, (-0.10, 0.0, 0.0))
    poses = interpolate_poses(T_pre, T_grasp, max_step_m=0.005)
    ik.set_q(np.zeros(17))
    Q = ik.solve_path([[HandTarget.from_pose("right", T, tool)] for T in poses],
                      [PostureTarget("right", "place-low", "forward-middle")])
    traj = time_parameterize(Q)
    kin = ik.kin
    a, b = T_pre[:3, 3], T_grasp[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    worst = 0.0
    for _, q, _ in traj.stream(100.0):
        kin.set_q(q)
        p = kin.p_world_tool("right", tool)
        worst = max(worst, float(np.linalg.norm(np.cross(p - a, u))))
    assert worst < 0.002
    np.testing.assert_allclose(kin.p_world_tool("right", tool), b, atol=1e-3)
