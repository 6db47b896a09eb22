"""release, tick by tick on the fake backend: the hand opens, the object is let go onto the
surface below and the hand retreats; the postcondition reads where the object came to rest."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from lfo_bt.testing import fake_context, make_task, run_task, run_tasks

CUP = {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}


def _lifted_cup(**backend_options):
    backend, ctx = fake_context("kitchen", **backend_options)
    runs = run_tasks(ctx, [make_task("grasp", **CUP), make_task("PC-NC", axis=[0, 0, 1], force=2.0)])
    assert all(r.succeeded for r in runs), runs[-1].reason
    return backend, ctx


def test_release_lets_the_cup_down_upright_in_the_release_area():
    backend, ctx = _lifted_cup()
    z_held = backend.world().objects["cup"].position[2]
    run = run_task(ctx, make_task("release", location="table-top"))
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert "letting go of cup" in run.log.messages() and "retreat" in run.log.messages()
    assert run.check.ok, run.check.reason
    w = backend.world()
    assert z_held > 0.83 and w.objects["cup"].position[2] == np.float64(0.785)  # fell 5 cm back onto the table
    assert not w.hands["left"].bodies and backend.holding("left") is None
    assert ctx.held["left"] is None and ctx.last_released == "cup"


def test_a_release_outside_its_area_fails_its_postcondition():
    backend, ctx = _lifted_cup()
    run = run_task(ctx, make_task("release", location="shelf-top"))
    assert run.succeeded  # the hand did let go ...
    assert not run.check.ok and run.check.reason.startswith("cup is not in shelf-top")  # ... in the wrong place


def test_nothing_held_is_a_release_failure():
    backend, ctx = fake_context("kitchen")
    run = run_task(ctx, make_task("release", location="table-top"))
    assert run.log.statuses == [Status.FAILURE]
    assert run.reason == "nothing to release: the right hand holds nothing"
    assert not run.check.ok and run.check.reason == "no release happened"
