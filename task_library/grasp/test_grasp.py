"""grasp, tick by tick on the fake backend: the hand goes to the object where it is *now*,
closes until it is pinched, and the postcondition reads the pinch from the world."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from lfo_bt.testing import behaviour_for, fake_context, make_task, postcondition_for, run_task, tick

CUP = {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}


def test_grasp_reaches_the_cup_where_it_is_now_and_holds_it():
    start = (0.30, 0.06, 0.785)  # 4 cm from the environment's nominal place
    backend, ctx = fake_context("kitchen", object_positions={"cup": start})
    run = run_task(ctx, make_task("grasp", **CUP))
    assert run.log.runs_then(Status.SUCCESS, at_least=100), run.reason
    assert run.log.messages()[:3] == ["to pre-grasp", "approach cup", "closing on cup"]
    assert run.check.ok, run.check.reason
    assert backend.holding("left") == "cup" and ctx.held["left"] == "cup" and ctx.active_hand == "left"
    np.testing.assert_allclose(backend.world().objects["cup"].position, start, atol=1e-6)  # taken, not pushed
    np.testing.assert_allclose(ctx.grasp_positions["cup"], start, atol=1e-6)


def test_grasp_takes_a_handle_without_moving_the_door():
    backend, ctx = fake_context("kitchen")
    run = run_task(ctx, make_task("grasp", object="fridge-door", hand="right", location="fridge-door-handle"))
    assert run.succeeded and run.check.ok, run.reason
    assert backend.holding("right") == "fridge-door"
    assert backend.world().articulations["fridge-door"].value == 0.0


def test_a_missed_grasp_fails_with_its_reason():
    backend, ctx = fake_context("kitchen")
    backend.miss_next_grasp("left")
    run = run_task(ctx, make_task("grasp", **CUP))
    assert run.log.runs_then(Status.FAILURE, at_least=100)
    assert "cup not pinched" in run.reason
    assert not run.check.ok and "cup is not in the left hand" in run.check.reason
    assert ctx.held["left"] is None and ctx.failures[0][0] == "grasp"


def test_a_cup_moved_away_during_the_approach_is_not_grasped():
    backend, ctx = fake_context("kitchen")
    task = make_task("grasp", **CUP)
    node = behaviour_for(task, ctx)
    moved = []

    def someone_moves_the_cup(i, c) -> None:
        if not moved and node.feedback_message == "approach cup":
            backend.move_object("cup", (0.27, -0.05, 0.785))  # 7 cm to the right
            moved.append(i)

    log = tick(node, ctx, on_tick=someone_moves_the_cup)
    assert moved and log.final == Status.FAILURE and "cup not pinched" in log.feedback[-1]
    assert not postcondition_for(task, ctx, node).ok


def test_an_object_that_is_gone_is_not_reached_for():
    backend, ctx = fake_context("kitchen")
    backend.remove_object("cup")
    ctx.step()  # the context reads the world once per control period: let one pass
    run = run_task(ctx, make_task("grasp", **CUP))
    assert run.log.statuses[-1] == Status.FAILURE and run.reason == "cup is not in the scene"
    assert not ctx.grasp_precondition(make_task("grasp", **CUP)).ok


def test_a_cup_seen_lower_than_it_stands_is_still_grasped_from_the_side():
    """A tracker 8 mm off in height puts the resting cup's centre (4.5 cm up) under the 4 cm
    "flat object" line.  With its height known to the environment model, the grasp is still a
    side grasp at its centre, half its height above the table; without it, the reading rules
    (the cup is taken from above, as the sponge is)."""
    import dataclasses

    from lfo_bt.skills.grasping import FLAT_M, grasp_plan

    backend, ctx = fake_context("kitchen")
    w = ctx.world()
    cup = w.objects["cup"]
    surface_z = 0.74
    assert cup.position[2] - surface_z > FLAT_M
    low = dataclasses.replace(cup, position=cup.position - np.array([0.0, 0.0, 0.008]))
    seen = dataclasses.replace(w, objects={**w.objects, "cup": low})
    ctx.world = lambda: seen  # what the robot believes
    plan = grasp_plan(ctx, "left", "cup", surface_z=surface_z)
    assert abs(plan.approach[2]) < 1e-9, "a side grasp comes in horizontally"
    assert abs(plan.T_goal[2, 3] - (surface_z + 0.09 / 2)) < 1e-6, "at the centre of the 9 cm cup"
    assert abs(low.position[2] - (cup.position[2] - 0.008)) < 1e-12, "the belief is not changed by planning"
    ctx.environment = ctx.environment.model_copy(update={"objects": [o.model_copy(update={"size": None}) for o in ctx.environment.objects]})
    assert grasp_plan(ctx, "left", "cup", surface_z=surface_z).approach[2] < -0.9, "read raw, the cup seen low is flat"


def test_a_short_cup_is_still_grasped_from_the_side():
    """Flat or tall is the object's shape (lower than it is long), not a height line: the
    shortest cup of the kitchen's variation (76.5 mm, its centre 3.8 cm up, under the 4 cm
    line) is a side grasp; the sponge (9 × 4 cm, 7 cm tall) stays one from above."""
    from lfo_bt.skills.grasping import FLAT_M, grasp_plan

    backend, ctx = fake_context("kitchen")
    surface_z = 0.74
    short = [o.model_copy(update={"size": (0.0476, 0.0476, 0.0765)}) if o.name == "cup" else o for o in ctx.environment.objects]
    ctx.environment = ctx.environment.model_copy(update={"objects": short})
    assert 0.0765 / 2 < FLAT_M
    plan = grasp_plan(ctx, "left", "cup", surface_z=surface_z)
    assert abs(plan.approach[2]) < 1e-9, "a side grasp comes in horizontally"
    assert plan.centre_below_m > 0.005, "grasped above its centre, which the hand then carries"
    assert grasp_plan(ctx, "left", "sponge", surface_z=surface_z).approach[2] < -0.9
