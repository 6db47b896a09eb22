"""The IK's speed work keeps what it answers (issue 13 item 7).

* with the warm start on (``IKOptions.warm_start_within_m``, off by default), a path's waypoint
  warm-started next to its answer is landed by "polish" alone, in a few QP steps, and still
  lands the hand within the polish's fraction of the tolerance; off, the path takes the old
  number of steps (the default plans exactly as before: benchmarks/check_ik_paths.py);
* the self-collision distance of a result, measured only when read, is the distance at the
  solution;
* a task at weight 0 is not re-aimed, and is re-aimed when its weight comes back.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_bt.motion import ik as ikm
from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP, HandTarget, PostureTarget, WholeBodyIK, build_problem, solve_ik
from lfo_bt.motion.ik_tasks import hand_residual
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, load_kinematics, pose_matrix
from lfo_bt.motion.primitives import arc_poses, path_ik_options


@pytest.fixture(scope="module")
def kin_mobile():
    kin = load_kinematics(mount="mobile")
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    return kin


def _hand_errors(kin, ik: WholeBodyIK, Q: np.ndarray, targets: list[HandTarget]) -> tuple[float, float]:
    """Largest position [m] and orientation [rad] error of the planned rows against their targets."""
    k = len(CONTROLLED_JOINTS)
    pos, ori = 0.0, 0.0
    for q, t in zip(Q, targets):
        kin.set_q(q[:k])
        if ik.moves_base():
            kin.set_base_q(q[k:])
        r = hand_residual(kin, t)
        pos, ori = max(pos, r.position_error), max(ori, r.orientation_error)
    return pos, ori


def test_path_waypoints_take_few_steps_and_land_the_hand(kin_mobile):
    """A 2 mm path with a posture that pulls the hand off (the old reach phase swung 0.15 rad
    away and back at every waypoint: ~17 QP steps), and a door arc (1 cm, 3° a waypoint)."""
    ys = np.linspace(-0.28, -0.12, 41)
    path = [HandTarget.from_pose("right", pose_matrix([0.30, y, 0.86]), GRASP_POINT_CUP["right"]) for y in ys]
    wb = WholeBodyIK(kinematics=kin_mobile, options=path_ik_options(move_base=True, warm_start_within_m=ikm.WARM_START_WITHIN_M,
                                                                    warm_start_within_rad=ikm.WARM_START_WITHIN_RAD))
    wb.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    kin_mobile.set_base_q([0.0, 0.0, 0.0])
    Q = wb.solve_path([[t] for t in path], [PostureTarget("right", "place-low", "forward-middle")])
    assert len(Q) == len(path)
    following = wb.path_qp_steps[1:]
    assert np.mean(following) <= 4.0, wb.path_qp_steps
    pos, ori = _hand_errors(kin_mobile, wb, Q, path)
    assert pos <= ikm.POLISH_CLOSE_FRACTION * 1e-3 + 1e-6 and ori <= math.radians(1.0)

    hinge = np.array([0.50, -0.09, 1.13])
    T0 = pose_matrix([0.40, -0.44, 1.13], [0.7071, 0.0, 0.0, -0.7071])
    arc = [HandTarget.from_pose("right", T, GRASP_POINT_BAR["right"]) for T in arc_poses(T0, hinge, [0.0, 0.0, -1.0], math.radians(60), step=0.01)[1:]]
    wb.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    kin_mobile.set_base_q([0.0, 0.0, 0.0])
    Qa = wb.solve_path([[t] for t in arc], max_joint_step=0.35)
    assert np.mean(wb.path_qp_steps[1:]) <= 4.0, wb.path_qp_steps
    pos, ori = _hand_errors(kin_mobile, wb, Qa, arc)
    assert pos <= ikm.POLISH_CLOSE_FRACTION * 1e-3 + 1e-6 and ori <= math.radians(1.0)
    assert float(np.max(np.abs(np.diff(Qa, axis=0)))) <= 0.35

    wb.options = path_ik_options(move_base=True)  # the default: no warm start
    wb.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    kin_mobile.set_base_q([0.0, 0.0, 0.0])
    wb.solve_path([[t] for t in path], [PostureTarget("right", "place-low", "forward-middle")])
    assert np.mean(wb.path_qp_steps[1:]) > 10.0, wb.path_qp_steps


def test_collision_distance_is_measured_at_the_solution_when_read():
    kin = load_kinematics()
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    res = solve_ik(kin, [HandTarget.from_pose("right", pose_matrix([0.22, -0.05, 0.95]), GRASP_POINT_CUP["right"])],
                   q_start=np.zeros(len(CONTROLLED_JOINTS)))
    kin.set_q(np.zeros(len(CONTROLLED_JOINTS)))  # the model moves on before the result is read
    d_zero = kin.self_collision_distance()
    kin.set_q(res.q_array)
    d_solution = kin.self_collision_distance()
    kin.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    assert res.min_collision_distance == d_solution
    assert d_solution != d_zero  # (the check could tell them apart)


def test_a_task_at_weight_zero_is_re_aimed_when_its_weight_comes_back():
    kin = load_kinematics()
    kin.set_T_world_base(pose_matrix([0.0, 0.0, 0.793]))
    kin.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    target = HandTarget.cylinder("right", [0.30, -0.20, 0.86], [0, 0, 1], GRASP_POINT_CUP["right"])
    pb = build_problem(kin, [target], [PostureTarget("right", "place-low", "forward-middle")])
    try:
        hand, seg = pb.hand_tasks[0], pb.segment_tasks[0]
        hand.configure("soft", 0.0)
        seg.scale(0.0)
        before_hand, before_seg = np.array(hand.pos.target_world), np.array(seg.task.R_a_b)
        q = kin.q()
        q[CONTROLLED_JOINTS.index("right_shoulder_pitch_joint")] -= 0.4
        kin.set_q(q)
        pb.update_tasks()  # both at weight 0: left as they were
        assert np.array_equal(hand.pos.target_world, before_hand) and np.array_equal(seg.task.R_a_b, before_seg)
        hand.configure("soft", 1.0)
        seg.scale(1.0)  # back on: aimed at the configuration now, as an update would
        aimed_hand, aimed_seg = np.array(hand.pos.target_world), np.array(seg.task.R_a_b)
        assert not np.array_equal(aimed_hand, before_hand) and not np.array_equal(aimed_seg, before_seg)
        pb.update_tasks()
        assert np.array_equal(hand.pos.target_world, aimed_hand) and np.allclose(seg.task.R_a_b, aimed_seg, atol=0.0)
    finally:
        ikm._restore_joint_limits(pb)
