"""Letting go of a door with the other arm near its panel (issue 13/14: a person's elbow-out
arm), on the fake backend's kinematics: the retreat's panel check and the idle arm's step aside;
and off a drawer (the kitchen's variation on the walking robot): the retreat's check of the idle
arm against the drawer, the sideways way off its bar along the front, the hooked hand's floor.

The MuJoCo runs these protect (the fixed stand's fridge, a door opened past 90° on the walking
robot) are in ``tests/test_release_sim.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS
from lfo_bt.motion.retarget import PANEL_CLEARANCE_M, body_points, panel_distance
from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.skills import grasping
from lfo_bt.testing import fake_context, make_task, tick

DOOR = "fridge-door"


def _door_open(deg: float):
    return fake_context("kitchen", articulation_values={DOOR: math.radians(deg)})


def _idle_panel_distance(ctx, q: np.ndarray) -> float:
    art = ctx.environment.articulation(DOOR)
    kin = ctx.primitives.ik.kin
    kin.set_q(dict(zip(CONTROLLED_JOINTS, q)))
    return panel_distance(body_points(kin, "left"), np.asarray(art.anchor, float), grasping.handle_point(ctx, DOOR), np.asarray(art.axis, float))


def _waist_yawed(q0: np.ndarray, *yaws: float) -> np.ndarray:
    i = CONTROLLED_JOINTS.index("waist_yaw_joint")
    rows = [q0]
    for y in yaws:
        q = q0.copy()
        q[i] = y
        rows.append(q)
    return np.array(rows)


def test_a_retreat_that_turns_the_idle_arm_into_an_open_door_is_refused():
    _, ctx = _door_open(90)
    check = grasping._panel_keeper(ctx, "right", DOOR)
    q0 = ctx.commanded_q()
    toward, away = _waist_yawed(q0, -0.25, -0.5), _waist_yawed(q0, 0.25)
    # the scene's geometry the test relies on: turning right sweeps the left arm into the panel
    assert _idle_panel_distance(ctx, toward[-1]) < PANEL_CLEARANCE_M < _idle_panel_distance(ctx, q0)
    why = check(toward)
    assert why is not None and "left arm" in why and DOOR in why
    assert check(away) is None
    assert check(q0[None, :]) is None  # staying put is always allowed


def test_an_idle_arm_already_near_the_panel_may_stay_but_not_come_nearer():
    _, ctx = _door_open(90)
    q_near = _waist_yawed(ctx.commanded_q(), -0.45)[-1]  # starts within the clearance
    d0 = _idle_panel_distance(ctx, q_near)
    assert d0 < PANEL_CLEARANCE_M
    check = grasping._panel_keeper(ctx, "right", DOOR)
    assert check(np.array([q_near, q_near])) is None
    nearer = _waist_yawed(q_near, -0.5, -0.55)
    assert _idle_panel_distance(ctx, nearer[-1]) < d0 - grasping.RETREAT_PANEL_SLACK_M
    assert check(nearer) is not None


def test_a_drawer_needs_no_panel_check():
    _, ctx = fake_context("kitchen")
    assert grasping._panel_keeper(ctx, "right", "drawer") is None


def test_the_idle_arm_steps_away_from_the_panel_with_the_waist_held():
    backend, ctx = _door_open(95)
    q0 = ctx.commanded_q()
    waist = [CONTROLLED_JOINTS.index(n) for n in ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")]
    right = [i for i, n in enumerate(CONTROLLED_JOINTS) if n.startswith("right_")]
    d0 = _idle_panel_distance(ctx, q0)
    moved = []

    class Aside(TaskBehaviour):  # a script steps the robot only inside a running behaviour
        def run(self) -> None:
            moved.append(grasping._idle_arm_aside(ctx, "right", DOOR))

    node = Aside(make_task("release", location="fridge-door-handle"), ctx, name="aside")
    node.setup_with_descendants()
    assert tick(node, ctx).runs_then(Status.SUCCESS)
    assert moved == [True]
    q1 = ctx.commanded_q()
    assert _idle_panel_distance(ctx, q1) > d0 + 0.5 * grasping.IDLE_ASIDE_M
    np.testing.assert_allclose(q1[waist], q0[waist], atol=1e-6)  # the waist held
    np.testing.assert_allclose(q1[right], q0[right], atol=1e-6)  # the released arm untouched
    assert ctx.notes["idle_aside"][-1]["object"] == DOOR


# --- a drawer (rel9): the idle arm kept off it, the hand off its bar along the front --------

DRAWER = "drawer"


def _idle_drawer_distances(ctx, q: np.ndarray) -> np.ndarray:
    """The idle left arm's and the trunk's points' plan distances to the drawer's centre line
    (the ray from the handle into the cabinet), as the keeper measures them."""
    kin = ctx.primitives.ik.kin
    kin.set_q(dict(zip(CONTROLLED_JOINTS, q)))
    h = grasping.handle_point(ctx, DRAWER)[:2]
    inward = -grasping.opening_direction(ctx, DRAWER)[:2]
    P = body_points(kin, "left")[:, :2] - h
    s = np.clip(P @ inward, 0.0, None)
    return np.linalg.norm(P - np.outer(s, inward), axis=1)


def test_a_retreat_that_turns_the_idle_arm_toward_an_open_drawer_is_refused():
    _, ctx = fake_context("kitchen", articulation_values={DRAWER: 0.2})
    check = grasping._drawer_keeper(ctx, "right", DRAWER)
    q0 = ctx.commanded_q()
    toward, away = _waist_yawed(q0, -0.1, -0.25), _waist_yawed(q0, 0.25)
    # the scene's geometry the test relies on: turning right carries the left arm toward the
    # drawer on the right (0.25 rad: the waist's turn in open-drawer's retreat, scene seed 12)
    d0 = _idle_drawer_distances(ctx, q0)
    assert np.max(d0 - _idle_drawer_distances(ctx, toward[-1])) > grasping.RETREAT_DRAWER_SLACK_M
    assert np.all(_idle_drawer_distances(ctx, away[-1])[2:] > d0[2:])  # the idle arm's points (after torso, pelvis)
    why = check(toward)
    assert why is not None and "left arm" in why and DRAWER in why
    assert check(away) is None
    assert check(_waist_yawed(q0, -0.01)) is None  # within the slack
    assert check(q0[None, :]) is None  # staying put is always allowed
    assert grasping._drawer_keeper(ctx, "right", DOOR) is None  # a door has the panel's check


def test_the_hand_backs_off_a_drawer_bar_along_the_front_not_the_rail():
    rail = np.array([-math.cos(0.17), -math.sin(0.17), 0.0])  # a cabinet turned 10°
    for off_deg in (0.0, 28.0, -20.0):  # the palm turned that far from the rail's normal
        a = math.atan2(rail[1], rail[0]) + math.pi / 2 + math.radians(off_deg)
        normal = np.array([math.cos(a), math.sin(a), 0.0])
        back = grasping._off_bar_direction(normal, rail)
        assert abs(float(back @ rail)) < 1e-9
        assert np.linalg.norm(back) == pytest.approx(1.0)
        assert math.degrees(math.acos(float(back @ -normal))) == pytest.approx(abs(off_deg), abs=1e-6)
    facing = -rail  # a palm facing the front: the rail's part is all there is; −normal kept
    np.testing.assert_allclose(grasping._off_bar_direction(facing, rail), rail)
    # against a stop, the part toward it stays (it cannot move the drawer); the other goes
    a = math.atan2(rail[1], rail[0]) + math.pi / 2 + math.radians(28.0)
    normal = np.array([math.cos(a), math.sin(a), 0.0])  # −normal has an outward part
    assert float(-normal @ rail) > 0.4
    np.testing.assert_allclose(grasping._off_bar_direction(normal, rail, stop=+1), -normal)  # open stop: kept
    assert abs(float(grasping._off_bar_direction(normal, rail, stop=-1) @ rail)) < 1e-9  # shut: taken out
    a = math.atan2(rail[1], rail[0]) + math.pi / 2 - math.radians(28.0)
    normal = np.array([math.cos(a), math.sin(a), 0.0])  # −normal has an inward part
    assert float(-normal @ rail) < -0.4
    np.testing.assert_allclose(grasping._off_bar_direction(normal, rail, stop=-1), -normal)  # shut: kept
    assert abs(float(grasping._off_bar_direction(normal, rail, stop=+1) @ rail)) < 1e-9  # open stop: taken out


def test_a_shut_drawer_lets_a_hooked_hand_open_fully():
    for value, stop, floor in ((0.0, -1, 0.0), (0.001, -1, 0.0), (0.2, 1, 0.4), (0.199, 1, 0.4), (0.05, 0, 0.4)):
        _, ctx = fake_context("kitchen", articulation_values={DRAWER: value})
        assert grasping._drawer_stop(ctx, DRAWER) == stop
        assert grasping._rail_hook_floor(ctx, DRAWER, 0.4) == floor
