"""What stands *beside* a path (lfo_bt.skills.clearance): the environment model's furniture as
the solid under each area, the other objects as their boxes, and the least sideways shift that
keeps a path's parts clear — allowed as near as it starts, never nearer."""

from __future__ import annotations

import numpy as np
import pytest

from lfo_bt.backend import ObjectPose
from lfo_bt.scene import load_environment
from lfo_bt.skills.clearance import SIDE_CLEARANCE_M, clearing_shift, depths, hand_parts, obstacles, penetration


def _seen(env):
    """The kitchen's objects where the environment model says they start, upright."""
    return {o.name: ObjectPose(np.asarray(o.position, float), np.array([1.0, 0.0, 0.0, 0.0])) for o in env.objects}


def test_the_shelf_stands_beside_the_table_top_and_the_held_object_is_left_out():
    env = load_environment("kitchen")
    table = env.area("table-top")
    surface = table.center[2] - table.size[2] / 2
    obs = {b.name: b for b in obstacles(env, _seen(env), exclude=("sponge",), surface_z=surface)}
    assert "shelf-top" in obs and "cup" in obs  # the shelf rises above the table, the cup stands on it
    assert "table-top" not in obs and "wipe-area" not in obs and "sponge" not in obs  # the surface itself, the held object
    assert not any(a.handle_area in obs for a in env.articulations)
    shelf = env.area("shelf-top")
    assert obs["shelf-top"].z_hi == pytest.approx(shelf.center[2] - shelf.size[2] / 2)  # solid up to the shelf's board
    cup = next(o for o in env.objects if o.name == "cup")
    assert obs["cup"].z_hi - obs["cup"].z_lo == pytest.approx(cup.size[2])


def test_a_hand_beside_the_shelf_is_shifted_out_of_it_by_the_least_side():
    env = load_environment("kitchen")
    shelf = env.area("shelf-top")
    obs = [b for b in obstacles(env, None) if b.name == "shelf-top"]
    lo_y = shelf.center[1] - shelf.size[1] / 2
    z = shelf.center[2] - shelf.size[2] / 2 - 0.06  # under the board: beside the shelf's side
    # a stroke whose hand reaches 3 cm past the shelf's near side
    path = np.array([[shelf.center[0] + dx, lo_y + 0.03, z] for dx in (-0.04, 0.0, 0.04)])
    depth, name = penetration(path, np.zeros(len(path)), obs)
    assert name == "shelf-top" and depth == pytest.approx(0.03 + SIDE_CLEARANCE_M, abs=1e-6)
    shift = clearing_shift(path, np.zeros(len(path)), obs)
    assert shift is not None
    np.testing.assert_allclose(shift, [0.0, -(0.03 + SIDE_CLEARANCE_M)], atol=2e-4)  # straight back out of its near side
    moved = path + np.array([shift[0], shift[1], 0.0])
    assert penetration(moved, np.zeros(len(moved)), obs)[1] is None
    # above the board it is not beside the shelf (a carry goes over it: clear_surfaces)
    over = path + np.array([0.0, 0.0, 0.12])
    assert penetration(over, np.zeros(len(over)), obs)[1] is None
    assert clearing_shift(path, np.zeros(len(path)), obs, max_shift_m=0.02) is None  # nothing that short clears it


def test_a_path_may_stay_as_near_as_it_starts_but_not_come_nearer():
    env = load_environment("kitchen")
    shelf = env.area("shelf-top")
    obs = [b for b in obstacles(env, None) if b.name == "shelf-top"]
    lo_y = shelf.center[1] - shelf.size[1] / 2
    z = shelf.center[2] - shelf.size[2] / 2 - 0.06
    start = np.array([[shelf.center[0], lo_y - 0.01, z]])  # 1 cm off the side: inside the 2 cm margin
    allow = depths(start, [0.0], obs)
    assert allow == {"shelf-top": pytest.approx(SIDE_CLEARANCE_M - 0.01)}
    along = start + np.array([[0.05, 0.0, 0.0]])  # along the side, no nearer
    assert penetration(np.vstack([start, along]), [0.0, 0.0], obs, allow=allow)[1] is None
    nearer = start + np.array([[0.05, 0.02, 0.0]])
    assert penetration(np.vstack([start, nearer]), [0.0, 0.0], obs, allow=allow)[0] == pytest.approx(0.02, abs=1e-6)


def test_the_hand_parts_include_the_wrist_behind_the_palm():
    T = np.eye(4)
    parts = hand_parts(T, (0.0, 0.0, 0.0))
    xs = [p[0] for p, _ in parts]
    assert min(xs) == pytest.approx(-0.06) and max(xs) == pytest.approx(0.10)
    assert len(hand_parts(T, (0.0, 0.0, 0.0), wrist=False)) == 8
