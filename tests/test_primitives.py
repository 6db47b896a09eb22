"""Physical primitives: Cartesian paths (pure), and real pick-place / door / drawer runs in
MuJoCo where objects move only through contact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo_bt.motion.primitives import arc_poses, line_poses, rotation_about, tool_pose, waypoint_poses


def _T(p, yaw=0.0):
    T = np.eye(4)
    T[:3, :3] = rotation_about((0, 0, 1), yaw)
    T[:3, 3] = p
    return T


def test_arc_keeps_the_radius_and_turns_the_hand():
    T0 = _T((0.40, -0.43, 1.09), -0.3)
    hinge, axis = np.array([0.5, -0.09, 0.94]), np.array([0.0, 0.0, -1.0])
    poses = arc_poses(T0, hinge, axis, math.radians(60), step=0.01)
    r0 = np.linalg.norm((T0[:3, 3] - hinge)[:2])
    P = np.array([T[:3, 3] for T in poses])
    np.testing.assert_allclose(np.linalg.norm((P - hinge)[:, :2], axis=1), r0, atol=1e-12)
    np.testing.assert_allclose(P[:, 2], 1.09)
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() <= 0.0101
    # the handle swings toward the robot (-x) and the hand turns clockwise seen from above
    assert P[-1, 0] < P[0, 0] - 0.2
    yaw_end = math.atan2(poses[-1][1, 0], poses[-1][0, 0])
    assert yaw_end == pytest.approx(-0.3 - math.radians(60), abs=1e-9)
    half = arc_poses(T0, hinge, axis, math.radians(60), turn=0.5)
    assert math.atan2(half[-1][1, 0], half[-1][0, 0]) == pytest.approx(-0.3 - math.radians(30), abs=1e-9)
    np.testing.assert_allclose(half[-1][:3, 3], poses[-1][:3, 3], atol=1e-12)


def test_lines_and_waypoints_are_straight_and_fine():
    a, b, c = _T((0.2, 0.0, 0.8)), _T((0.2, 0.0, 0.95), 0.2), _T((0.2, 0.3, 0.95), 0.2)
    poses = waypoint_poses([a, b, c], step=0.01)
    P = np.array([T[:3, 3] for T in poses])
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() <= 0.01 + 1e-12
    np.testing.assert_allclose(poses[-1], c)
    assert any(np.allclose(T, b) for T in poses)  # passes the corner
    assert len(line_poses(a, b, 0.05)) == 4
    Tt = tool_pose(_T((1.0, 0.0, 0.0), math.pi / 2), (0.1, 0.0, 0.0))
    np.testing.assert_allclose(Tt[:3, 3], (1.0, 0.1, 0.0), atol=1e-12)


# --- in MuJoCo ---------------------------------------------------------------------------

SEEDS = list(range(10))


@pytest.fixture(scope="module")
def sim():
    from lfo_bt.motion.primitives import Primitives
    from plugins.mujoco_backend import MujocoBackend

    b = MujocoBackend(seed=0, randomize=True)
    p = Primitives(b)
    yield b, p
    b.close()


@pytest.mark.parametrize("seed", SEEDS)
def test_pick_lift_carry_place_cup_on_shelf(sim, seed):
    from lfo_bt.testing.scripted import pick_and_place_cup

    b, p = sim
    b.reset(seed=seed, randomize=True)
    rep = pick_and_place_cup(b, p)
    cup = rep.world.objects["cup"]
    assert rep.ok, rep.summary()
    assert b.environment.area("shelf-top").contains(cup.position)
    assert cup.tilt < math.radians(15)
    assert "cup" not in rep.world.hands["left"].bodies
    assert rep.figures["lifted"] > 0.13  # the 15 cm lift raised the cup itself
    assert rep.figures["carried"] > 0.25


@pytest.mark.parametrize("seed", [0, 3])
def test_pull_fridge_door_open_along_an_arc(sim, seed):
    from lfo_bt.testing.scripted import open_fridge_door

    b, p = sim
    b.reset(seed=seed, randomize=True)
    rep = open_fridge_door(b, p, angle_deg=68.0)
    assert rep.ok, rep.summary()
    assert math.degrees(rep.figures["held_value"]) >= 60.0  # while the hand still held it
    assert rep.figures["angle_deg"] >= 60.0, rep.summary()  # and after letting go
    assert "fridge_door" not in rep.world.hands["right"].bodies


@pytest.mark.parametrize("seed", [0, 5])
def test_pull_drawer_open(sim, seed):
    from lfo_bt.testing.scripted import open_drawer

    b, p = sim
    b.reset(seed=seed, randomize=True)
    rep = open_drawer(b, p, fraction=0.9)
    assert rep.ok, rep.summary()
    assert rep.figures["fraction"] >= 0.8, rep.summary()
    assert "drawer" not in rep.world.hands["right"].bodies
