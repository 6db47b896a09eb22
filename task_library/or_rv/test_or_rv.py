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
