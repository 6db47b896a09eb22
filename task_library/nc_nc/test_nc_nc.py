"""NC-NC (carry), tick by tick on the fake backend: the demonstrated waypoints, re-anchored at
the object, carried upright; the postcondition measures the end against the last waypoint."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, make_task, run_task, run_tasks

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pick-carry-place-cup.json"


def _lifted(**backend_options):
    grasp, lift, carry, *_ = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen", **backend_options)
    assert all(r.succeeded for r in run_tasks(ctx, [grasp, lift]))
    return backend, ctx, carry


def test_carry_takes_the_cup_along_the_waypoints_to_their_end():
    backend, ctx, carry = _lifted()
    touched = []
    run = run_task(ctx, carry, on_tick=lambda i, c: touched.append(bool(c.world().object_contacts["cup"])))
    assert run.log.runs_then(Status.SUCCESS, at_least=100), run.reason
    assert run.check.ok, run.check.reason
    cup = backend.world().objects["cup"]
    end = np.asarray(carry.skill.waypoints[-1])
    np.testing.assert_allclose(run.outcome.goal[:2], end[:2], atol=1e-9)  # the shift fades out: it ends where it was shown
    assert end[2] - 1e-9 <= run.outcome.goal[2] <= end[2] + 0.01  # at most lifted a little clear of the shelf (skills.clearance)
    assert np.linalg.norm(cup.position - end) < 0.01
    assert np.degrees(cup.tilt) < 5  # upright all the way
    assert not any(touched)  # never down on the table on the way


def test_carry_starts_where_the_cup_is_and_still_ends_where_it_was_shown():
    backend, ctx, carry = _lifted(object_positions={"cup": (0.30, 0.05, 0.785)})  # 3 cm off the demonstration's start
    run = run_task(ctx, carry)
    assert run.succeeded and run.check.ok, run.reason
    assert np.linalg.norm(backend.world().objects["cup"].position - np.asarray(carry.skill.waypoints[-1])) < 0.01


def test_a_waypoint_out_of_reach_fails_with_no_motion():
    backend, ctx, carry = _lifted()
    far = make_task("NC-NC", waypoints=[[0.27, 0.02, 0.93], [1.20, 0.02, 0.93]])
    run = run_task(ctx, far)
    assert run.log.final == Status.FAILURE and "carry cup: no motion" in run.reason
    assert not run.check.ok


def test_a_cup_turning_in_the_hand_is_noted_where_it_turns():
    """The carry's tilt watch: a held cup that turns past 15° in the hand is noted with where
    and how far along the path it happened (the release, later, would only say "not on the
    shelf"); the carry goes on (the place may set it upright again)."""
    import dataclasses

    from lfo_bt.testing.fake_backend import _rotation_about

    backend, ctx, carry = _lifted()
    side = ctx.active_hand

    def turn(i, c):
        g = backend._grip[side]
        if i == 40 and g is not None:  # 20°: past the release's upright rule, short of the stop
            R = np.eye(4)
            R[:3, :3] = _rotation_about(np.array([1.0, 0.0, 0.0]), np.radians(20.0))
            backend._grip[side] = dataclasses.replace(g, T_palm_object=R @ g.T_palm_object)

    run = run_task(ctx, carry, on_tick=turn)
    assert run.succeeded and run.check.ok, run.reason
    (note,) = ctx.notes["carry_tilt"]
    assert 15 < note["tilt_deg"] <= note["max_tilt_deg"] < 25 and 0 <= note["along_m"] < note["path_m"]
    assert note["t"] < backend.world().time  # when it turned, not at the end
    # a cup that stays upright is not noted
    backend2, ctx2, carry2 = _lifted()
    assert run_task(ctx2, carry2).succeeded and "carry_tilt" not in ctx2.notes
