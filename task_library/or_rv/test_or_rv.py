"""OR-RV (start opening a door), tick by tick on the fake backend: the held handle is pulled a
few degrees about the hinge off the closed stop; a locked door stops the pull."""

from __future__ import annotations

import math
from pathlib import Path

from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, run_task

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "open-fridge.json"


def _held_door(locked: bool = False):
    grasp, detach, *_ = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen")
    if locked:
        backend.lock("fridge-door")
    assert run_task(ctx, grasp).succeeded
    return backend, ctx, detach


def test_the_door_is_pulled_off_its_stop():
    backend, ctx, detach = _held_door()
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.check.ok, run.check.reason
    value = backend.world().articulations["fridge-door"].value
    assert run.outcome.detach <= value < run.outcome.detach + math.radians(3)
    assert backend.holding("right") == "fridge-door"


def test_a_locked_door_does_not_follow():
    backend, ctx, detach = _held_door(locked=True)
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.FAILURE, at_least=10)
    assert "the fridge-door does not follow the hand" in run.reason
    assert backend.world().articulations["fridge-door"].value == 0.0
    assert not run.check.ok and run.check.reason == "fridge-door 0.0° off its stop"


def _stuck_door(breakaway_N: float, force: float | None = None):
    grasp, detach, *_ = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen", force=force)
    backend.stick("fridge-door", breakaway_N)
    assert run_task(ctx, grasp).succeeded
    return backend, ctx, detach


def test_a_latched_door_fails_naming_the_force():
    """The model's 10 N + 40 %: a latch that holds to 200 N stops the pull at 14 N, with the
    force in the reason (not the slip guard's "does not follow"), and the report's record has it."""
    backend, ctx, detach = _stuck_door(200.0)
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.FAILURE, at_least=10)
    assert "the fridge-door needs more than 14 N (limit 10 N + 40 %" in run.reason, run.reason
    assert backend.world().articulations["fridge-door"].value == 0.0 and backend.holding("right") == "fridge-door"
    rec = ctx.notes["forces"][id(detach)]
    assert (rec.demonstrated_N, rec.commanded_N, rec.limit_N, rec.within) == (10.0, 10.0, 14.0, False)
    assert rec.measured_N > 14.0


def test_force_override_raises_the_limit():
    """``--force 20``: the limit is 28 N; a door stuck below that breaks free and opens."""
    backend, ctx, detach = _stuck_door(200.0, force=20.0)
    run = run_task(ctx, detach)
    assert "needs more than 28 N (limit 20 N + 40 %" in run.reason, run.reason
    backend, ctx, detach = _stuck_door(18.0, force=20.0)  # 18 N breaks it: under 28 N, over 14 N
    run = run_task(ctx, detach)
    assert run.succeeded and run.check.ok, run.reason
    rec = ctx.notes["forces"][id(detach)]
    assert rec.commanded_N == 20.0 and rec.within and rec.limit_N == 28.0
