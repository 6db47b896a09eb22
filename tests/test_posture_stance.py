"""The stance follows the posture, and the IK says where the posture does not fit the body (issue 14).

Kinematics only (no MuJoCo): the demonstrated directions with the robot's segment lengths fix
where the torso stands relative to a hand target (:mod:`lfo_bt.motion.posture_stance`), the
stance chooser tries that pose first among those that reach everything, and a path whose
posture cannot fit the robot's arm is reported with the wrist's offset.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.motion.ik import HandTarget, PostureTarget, WholeBodyIK, posture_misfit
from lfo_bt.motion.kinematics import load_kinematics, pose_matrix
from lfo_bt.motion.posture_stance import arm_geometry, posture_mismatch_m, posture_point, posture_stance

#: three arm shapes (shoulder pitch, roll, yaw, elbow; wrist straight) a person might show
_ARMS = [(-0.6, -0.3, 0.0, 0.6), (-0.9, -0.1, 0.2, 0.3), (-0.3, -0.5, -0.2, 1.0)]


def _mobile():
    kin = load_kinematics(mount="mobile", with_collisions=False)
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    kin.set_q(np.zeros(len(kin.controlled_joints)))
    return kin


def _shown(kin, base_q):
    """Posture points of the robot's own right arm in the shapes :data:`_ARMS`, standing at ``base_q``:
    the palm's pose and the arm's unit directions (body frame)."""
    arm = kin.description.arm_joints["right"]
    kin.set_base_q(np.asarray(base_q, float))
    out = []
    for shape in _ARMS:
        q = np.zeros(len(kin.controlled_joints))
        for j, v in zip(arm, shape):
            q[kin.controlled_joints.index(j)] = v
        kin.set_q(q)
        up, fore = kin.segment_vectors_body("right")
        out.append((kin.T_world_frame(kin.palm_frame["right"]), up / np.linalg.norm(up), fore / np.linalg.norm(fore)))
    kin.set_q(np.zeros(len(kin.controlled_joints)))
    kin.set_base_q(np.zeros(3))
    return out


def test_the_posture_stance_is_where_the_shown_arm_stood():
    kin = _mobile()
    true = np.array([0.12, -0.07, 0.25])
    geo = arm_geometry(kin, "right")
    assert 0.15 < geo.upper_m < 0.25 and 0.10 < geo.fore_m < 0.20  # the G1's own (short) segments
    pts = [posture_point(geo, T, (0.0, 0.0, 0.0), u, f) for T, u, f in _shown(kin, true)]
    fit = posture_stance(kin, "right", pts, geo)
    assert fit is not None
    # within the model's approximation: the shoulder point moves ~1 cm as the shoulder pitches,
    # the model holds it where it is at the zero pose
    assert np.linalg.norm(fit.base_q[:2] - true[:2]) < 0.03
    assert abs(fit.base_q[2] - true[2]) < math.radians(5.0)
    assert fit.xy_misfit_m < 0.01 and fit.z_mismatch_m < 0.01
    # where it stands now (the origin), the shown arm would not fit the targets
    assert posture_mismatch_m(kin, "right", pts, np.zeros(3), geo) > 0.08 > 0.015 > posture_mismatch_m(kin, "right", pts, true, geo)
    assert np.allclose(kin.base_q(), 0.0)  # the model is left where it was
    assert posture_stance(load_kinematics(mount="fixed", with_collisions=False), "right", pts) is None  # a stand cannot walk


def test_a_path_whose_posture_does_not_fit_the_robots_arm_says_so():
    kin = load_kinematics(mount="fixed")
    ik = WholeBodyIK(kinematics=kin)
    shoulder = kin.T_world_frame(kin.segment_point_frames["right"][0])[:3, 3]
    # a hand path at the shoulder's height, in front: a person's arm hanging down (place-low)
    # cannot put the robot's hand there, whatever the elbow does
    path = [[HandTarget("right", shoulder + np.array([0.25, -0.05 + 0.01 * i, 0.0]), "none")] for i in range(4)]
    hanging = [PostureTarget("right", "place-low", "place-low")]
    ik.solve_path_prefix(path, hanging)
    assert [i for i, _ in ik.posture_misfit] == [0, 1, 2, 3]
    ik.solve_path_prefix(path, [PostureTarget("right", "place-low", "place-low", weight=0.0)])
    assert ik.posture_misfit == []  # a posture at weight 0 asks nothing, so nothing failed to follow it
    d = posture_misfit(kin, hanging[0], ik.options.pole_offset_deg)
    assert d[2] < -0.15  # the codes put the wrist far below the target: proportions, not the solver
    # the robot's own shape at the target fits: nothing reported
    up, fore = kin.segment_vectors_body("right")
    own = [PostureTarget("right", tuple(up / np.linalg.norm(up)), tuple(fore / np.linalg.norm(fore)))]
    ik.solve_path_prefix(path[-1:], own)
    assert ik.posture_misfit == []
