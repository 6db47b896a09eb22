"""PR-OP (close a drawer), tick by tick on the fake backend: an open drawer is pushed along the
rail onto its closed stop; a door is not a drawer."""

from __future__ import annotations

from pathlib import Path

import pytest
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, make_task, run_task

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "close-drawer.json"


def test_an_open_drawer_is_pushed_shut():
    tasks = example_tasks(EXAMPLE)
    grasp, close = tasks[0], tasks[-2]
    backend, ctx = fake_context("kitchen", articulation_values={"drawer": 0.12})
    assert run_task(ctx, grasp).succeeded  # the handle, where the open drawer has carried it
    run = run_task(ctx, close)
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.check.ok, run.check.reason
    assert run.outcome.start == pytest.approx(0.12)
    assert backend.world().articulations["drawer"].value < 0.006
    assert backend.holding("right") == "drawer"


def test_pushing_a_door_as_a_drawer_is_refused():
    backend, ctx = fake_context("kitchen")
    assert run_task(ctx, make_task("grasp", object="fridge-door", hand="right", location="fridge-door-handle")).succeeded
    run = run_task(ctx, make_task("PR-OP", axis=[1, 0, 0], force=8.0))
    assert run.log.statuses == [Status.FAILURE]
    assert run.reason == "PR-OP needs a sliding part; fridge-door is revolute"
    assert not run.check.ok and run.check.reason == "fridge-door is not a drawer (revolute)"
