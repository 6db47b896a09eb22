"""RV-OR (close a door), tick by tick on the fake backend: an open door is turned back about
its hinge onto the closed stop; without a handle in hand there is nothing to close."""

from __future__ import annotations

import math
from pathlib import Path

from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, make_task, run_task

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "close-fridge.json"


def test_an_open_door_is_closed():
    tasks = example_tasks(EXAMPLE)
    grasp, close = tasks[0], tasks[-2]
    backend, ctx = fake_context("kitchen", articulation_values={"fridge-door": math.radians(25)})
    assert run_task(ctx, grasp).succeeded  # the handle, where the open door has turned it
    run = run_task(ctx, close)
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.check.ok, run.check.reason
    assert math.degrees(backend.world().articulations["fridge-door"].value) < 2.0
    assert backend.holding("right") == "fridge-door"


def test_no_handle_in_hand_is_a_failure():
    backend, ctx = fake_context("kitchen")
    run = run_task(ctx, make_task("RV-OR", axis=[1, 0, 0], force=10.0))
    assert run.log.statuses == [Status.FAILURE]
    assert run.reason == "the right hand holds no handle (holding nothing)"
    assert not run.check.ok and run.check.reason == "no door held"


def test_a_closed_drawer_in_hand_is_not_a_closed_door():
    backend, ctx = fake_context("kitchen")
    assert run_task(ctx, make_task("grasp", object="drawer", hand="right", location="drawer-handle")).succeeded
    run = run_task(ctx, make_task("RV-OR", axis=[1, 0, 0], force=10.0))
    assert run.log.statuses == [Status.FAILURE] and run.reason == "RV-OR needs a hinged part; drawer is prismatic"
    assert not run.check.ok and run.check.reason == "drawer is not a door (prismatic)"
