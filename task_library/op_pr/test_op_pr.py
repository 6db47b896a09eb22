"""OP-PR (start opening a drawer), tick by tick on the fake backend: the held handle is pulled
along the rail until the drawer has left its closed stop; a locked drawer stops the pull."""

from __future__ import annotations

from pathlib import Path

from py_trees.common import Status

from lfo_bt.skills import TRANSITION_TRAVEL_M, ArticulationAim
from lfo_bt.testing import example_tasks, fake_context, run_task

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "open-drawer.json"


def _held_drawer(locked: bool = False):
    grasp, detach, *_ = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen")
    if locked:
        backend.lock("drawer")
    assert run_task(ctx, grasp).succeeded
    return backend, ctx, detach


def test_the_drawer_is_pulled_off_its_stop():
    backend, ctx, detach = _held_drawer()
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.check.ok, run.check.reason
    assert isinstance(run.outcome, ArticulationAim) and run.outcome.start == 0.0
    value = backend.world().articulations["drawer"].value
    assert TRANSITION_TRAVEL_M <= value < TRANSITION_TRAVEL_M + 0.01
    assert backend.holding("right") == "drawer"
    assert run.log.messages()[-1] == "drawer 5/5 cm"


def test_a_locked_drawer_does_not_follow():
    backend, ctx, detach = _held_drawer(locked=True)
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.FAILURE, at_least=10)
    assert "the drawer does not follow the hand" in run.reason and "locked or blocked?" in run.reason
    assert backend.world().articulations["drawer"].value == 0.0
    assert not run.check.ok and run.check.reason == "drawer 0.0 cm off its stop"


def test_a_stuck_drawer_fails_naming_the_force():
    """The model's 8 N + 40 % along the rail: a drawer stuck to 100 N stops the pull at 11.2 N."""
    grasp, detach, *_ = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen")
    backend.stick("drawer", 100.0)
    assert run_task(ctx, grasp).succeeded
    run = run_task(ctx, detach)
    assert run.log.runs_then(Status.FAILURE, at_least=10)
    assert "the drawer needs more than 11.2 N (limit 8 N + 40 %" in run.reason, run.reason
    assert backend.world().articulations["drawer"].value == 0.0
