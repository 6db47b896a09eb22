"""Whole-body IK: hand targets, limits, self-collision, posture mimicry (placo, G1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("placo")

from lfo_bt.errors import PlanningError  # noqa: E402
from lfo_bt.model.posture import Direction  # noqa: E402
from lfo_bt.motion.evaluation import evaluate_mimicry, sample_demonstrations  # noqa: E402
from lfo_bt.motion.ik import (  # noqa: E402
    GRASP_POINT_CUP,
    HandTarget,
    IKOptions,
    PostureTarget,
    WholeBodyIK,
    solve_ik,
)
from lfo_bt.motion.kinematics import (  # noqa: E402
    ARM_JOINTS,
    CONTROLLED_JOINTS,
    PALM_FRAME,
    limits_arrays,
    load_kinematics,
    pose_matrix,
)

T_WORLD_BASE = pose_matrix([0.0, 0.0, 0.793])
ZERO = np.zeros(len(CONTROLLED_JOINTS))


@pytest.fixture(scope="module")
def kin():
    k = load_kinematics()
    k.set_T_world_base(T_WORLD_BASE)
    return k


def _within_limits(q: np.ndarray) -> bool:
    lim = limits_arrays()
    return bool(np.all(q >= lim["lower"] - 1e-9) and np.all(q <= lim["upper"] + 1e-9))


def test_hits_reachable_targets_within_1mm_and_limits(kin):
    """Targets taken from FK of random configurations must be hit to 1 mm, 1°, inside limits."""
    demos = sample_demonstrations(kin, 16, seed=3, p_palm_tool=GRASP_POINT_CUP)
    for d in demos:
        res = solve_ik(kin, [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)], q_start=ZERO)
        h = res.hands[d.side]
        assert h.position_error < 1e-3, (d.side, h)
        assert h.orientation_error < math.radians(1.0)
        assert _within_limits(res.q_array)
        # the tool point, recomputed independently by FK of the returned q, is on target
        kin.set_q(res.q)
        T = kin.T_world_frame(PALM_FRAME[d.side])
        p_tool = T[:3, :3] @ np.array(d.p_palm_tool) + T[:3, 3]
        assert np.linalg.norm(p_tool - d.T_world_tool[:3, 3]) < 1e-3


def test_other_arm_stays_put_and_hands_never_move(kin):
    q0 = ZERO.copy()
    q0[CONTROLLED_JOINTS.index("left_elbow_joint")] = 0.7
    kin.set_q(q0)
    kin.set_q({"right_hand_index_0_joint": 0.4})
    res = solve_ik(kin, [HandTarget.from_pose("right", pose_matrix([0.30, -0.18, 0.88]))], q_start=q0)
    assert res.hands["right"].position_error < 1e-3
    for j in ARM_JOINTS["left"]:
        assert res.q[j] == pytest.approx(q0[CONTROLLED_JOINTS.index(j)], abs=1e-9)
    assert kin.robot.get_joint("right_hand_index_0_joint") == pytest.approx(0.4)


def test_both_hands_at_once(kin):
    T_r = pose_matrix([0.32, -0.15, 0.90])
    T_l = pose_matrix([0.32, 0.15, 0.90])
    res = solve_ik(kin, [HandTarget.from_pose("right", T_r), HandTarget.from_pose("left", T_l)], q_start=ZERO)
    assert res.hands["right"].position_error < 1e-3 and res.hands["left"].position_error < 1e-3


def test_palm_axis_target_leaves_rotation_free(kin):
    """Only the palm normal is constrained: the tool point and that axis are on target."""
    axis = np.array([0.0, 1.0, 1.0]) / math.sqrt(2)
    t = HandTarget.palm_axis("right", [0.33, -0.22, 0.84], axis_world=axis, p_palm_tool=GRASP_POINT_CUP["right"])
    res = solve_ik(kin, [t], q_start=ZERO)
    assert res.hands["right"].position_error < 1e-3
    T = kin.T_world_frame(PALM_FRAME["right"])
    assert float(T[:3, 1] @ axis) > math.cos(math.radians(1.0))


#: The kitchen's cup, scene seed 480 on the fixed stand, at the start of its carry: the joints
#: measured then, the cup's axis read from the holding palm (so the target axis *is* the palm's),
#: and the first waypoint 9 mm above (logged from ``lfo-bt run pick-carry-place-cup.json
#: --randomize --seed 480 --mount fixed``).
CARRY_480_Q = [0.037988526847337264, 0.05711511073453023, -0.06830703621797204, -0.2162835050147514,
               -0.06494351695688516, -0.06523885617213515, 0.8353478102736368, -0.026306163980401122,
               -0.5641159326160395, -0.3180299052986217] + [0.0] * 7
CARRY_480_TARGET = [0.2739851563470489, 0.04081691434293479, 0.8439909605550676]
CARRY_480_AXIS = [-1.9293711961410054e-07, -2.392474055534777e-07, 0.9999999999999529]


def test_an_axis_target_read_from_the_palm_itself_is_solved(kin):
    """Where the target axis is the palm's own, placo's axis task normalizes a zero cross
    product and its QP returned "NaN in the QP solution": seed 480's carry failed at its
    first waypoint (and so did 1 of the 500 soak episodes)."""
    opts = IKOptions(posture_seed_iterations=0, position_tolerance=0.006, waist_regularization=1e-2,
                     arm_regularization=1e-3, restarts=0)  # the carry's own (path_ik_options)
    axis_palm = np.array([0.0, 0.0, 1.0])
    t = HandTarget(side="left", position_world=np.array(CARRY_480_TARGET), orientation="axis", axis_palm=axis_palm,
                   axis_world=np.array(CARRY_480_AXIS), p_palm_tool=(0.054, -0.0456, 0.0), orientation_weight=0.5)
    res = solve_ik(kin, [t], q_start=np.array(CARRY_480_Q), options=opts)
    assert res.reached and res.hands["left"].position_error < 1e-3
    assert float(kin.T_world_frame(PALM_FRAME["left"])[:3, :3] @ axis_palm @ np.array(CARRY_480_AXIS)) > math.cos(math.radians(1.0))


def test_unreachable_target_raises_planning_error_with_reason(kin):
    with pytest.raises(PlanningError, match="right hand .* mm"):
        solve_ik(kin, [HandTarget.from_pose("right", pose_matrix([1.5, -0.2, 0.9]))], q_start=ZERO)
    # without raising, the residual tells how far it is
    res = solve_ik(
        kin, [HandTarget.from_pose("right", pose_matrix([1.5, -0.2, 0.9]))], q_start=ZERO,
        options=IKOptions(raise_on_failure=False),
    )
    assert not res.reached and res.hands["right"].position_error > 0.5
    assert _within_limits(res.q_array)


def test_self_collision_keeps_arm_out_of_torso(kin):
    """A hand target inside the chest is refused by the collision constraint, not reached."""
    kin.set_q(ZERO)
    T_chest = kin.T_world_frame("torso_link") @ pose_matrix([0.02, 0.0, 0.12])
    res = solve_ik(kin, [HandTarget("right", T_chest[:3, 3], "none")], q_start=ZERO,
                   options=IKOptions(raise_on_failure=False, lock_waist=True))
    assert res.min_collision_distance > 0.003
    assert res.hands["right"].position_error > 0.03
    # and the same target with the constraint off goes into the torso: the test can fail
    res_off = solve_ik(
        kin, [HandTarget("right", T_chest[:3, 3], "none")], q_start=ZERO,
        options=IKOptions(raise_on_failure=False, self_collision=False, lock_waist=True),
    )
    assert kin.self_collision_distance() < 0.0 and res_off.hands["right"].position_error < 0.02


def test_cross_body_reach_keeps_upper_arm_clear(kin):
    """The robots/g1/NOTES.md failure: reaching across pushed the upper arm into the torso."""
    res = solve_ik(
        kin, [HandTarget("right", np.array([0.28, 0.12, 0.90]), "none")], q_start=ZERO,
        options=IKOptions(raise_on_failure=False),
    )
    assert res.min_collision_distance > 0.003


def test_posture_mimicry_agreement(kin):
    """Demonstrated codes are reproduced in ≥ 90 % of cases with the hand within 1 cm."""
    demos = sample_demonstrations(kin, 40, seed=11, p_palm_tool=GRASP_POINT_CUP)
    rep = evaluate_mimicry(kin, demos)
    print(f"\nposture mimicry: {rep.matched}/{rep.n} = {100 * rep.agreement:.1f} % "
          f"(hand within {rep.hand_tolerance * 100:.0f} cm: {rep.reached}, failed: {rep.failed}, "
          f"max hand error {rep.max_position_error * 1000:.2f} mm)")
    assert rep.agreement >= 0.90
    assert rep.within_limits
    assert rep.min_collision_distance > 0.0


def test_posture_tasks_are_what_makes_the_difference(kin):
    """Control: the same targets without posture tasks reproduce far fewer codes."""
    demos = sample_demonstrations(kin, 20, seed=11, p_palm_tool=GRASP_POINT_CUP)
    with_p = evaluate_mimicry(kin, demos)
    matched_without = 0
    for d in demos:
        res = solve_ik(kin, [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)], q_start=ZERO,
                       options=IKOptions(raise_on_failure=False))
        matched_without += kin.posture_codes(d.side) == (d.upper_arm, d.forearm)
    assert with_p.matched >= matched_without + 4


def test_posture_only_points_segments_along_codes(kin):
    res = solve_ik(kin, [], [PostureTarget("left", "left-middle", "forward-middle")], q_start=ZERO)
    assert res.postures["left"] == (Direction("left-middle"), Direction("forward-middle"))
    assert res.posture_match["left"]


def test_solve_path_is_continuous(kin):
    ik = WholeBodyIK(T_WORLD_BASE, kinematics=kin)
    ik.set_q(ZERO)
    ys = np.linspace(-0.25, -0.10, 12)
    path = [[HandTarget.from_pose("right", pose_matrix([0.30, y, 0.86]), GRASP_POINT_CUP["right"])] for y in ys]
    Q = ik.solve_path(path, [PostureTarget("right", "place-low", "forward-middle")])
    assert Q.shape == (12, len(CONTROLLED_JOINTS))
    assert np.max(np.abs(np.diff(Q, axis=0))) < 0.3


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError):
        HandTarget("middle", np.zeros(3), "none")
    with pytest.raises(ValueError):
        HandTarget("right", np.zeros(3), "full")
    with pytest.raises(ValueError):
        HandTarget("right", np.zeros(3), "full", R_world_palm=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError):
        PostureTarget("right", "nowhere", "forward-middle")


def test_two_hands_to_one_point_do_not_collide(kin):
    """Both hands asked for the same spot: the arm–arm pairs keep them apart."""
    p = np.array([0.30, 0.0, 0.90])
    res = solve_ik(kin, [HandTarget("right", p, "none"), HandTarget("left", p, "none")], q_start=ZERO,
                   options=IKOptions(raise_on_failure=False))
    assert res.min_collision_distance > 0.0
    gap = np.linalg.norm(res.hands["right"].p_world_tool - res.hands["left"].p_world_tool)
    assert gap > 0.04  # two palms (4.5 cm thick boxes) cannot share a point
