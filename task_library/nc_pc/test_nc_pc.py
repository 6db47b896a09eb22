"""NC-PC (place), tick by tick on the fake backend: the held object goes down along the axis
until its contact force with a surface is felt; no surface within reach is a failure."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from lfo_bt.skills import CONTACT_FORCE_N, TRANSITION_TRAVEL_M, SurfaceContact
from lfo_bt.testing import fake_context, make_task, run_task, run_tasks

CUP = {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}
PLACE = {"axis": [0, 0, -1], "force": 2.0}


def _lifted_cup():
    backend, ctx = fake_context("kitchen")
    assert all(r.succeeded for r in run_tasks(ctx, [make_task("grasp", **CUP), make_task("PC-NC", axis=[0, 0, 1], force=2.0)]))
    return backend, ctx


def test_place_stops_on_the_felt_table():
    backend, ctx = _lifted_cup()
    forces = []
    run = run_task(ctx, make_task("NC-PC", **PLACE), on_tick=lambda i, c: forces.append(sum(c.world().object_contacts["cup"].values())))
    assert run.log.runs_then(Status.SUCCESS, at_least=20), run.reason
    assert run.check.ok, run.check.reason
    assert isinstance(run.outcome, SurfaceContact) and run.outcome.on == ("table-top",)
    assert run.outcome.force_N >= CONTACT_FORCE_N
    assert run.outcome.moved_m == pytest.approx(TRANSITION_TRAVEL_M, abs=0.003)  # along the axis: down
    assert forces[0] == 0.0 and forces[-1] >= CONTACT_FORCE_N  # free in the air, then pressed on the table
    w = backend.world()
    assert w.objects["cup"].position[2] == pytest.approx(0.785) and w.hands["left"].thumb_and_finger("cup")


def test_no_surface_below_is_a_place_failure():
    backend, ctx = _lifted_cup()
    backend.remove_surface("table-top")  # the table is gone (the floor is 0.7 m down)
    run = run_task(ctx, make_task("NC-PC", **PLACE))
    assert run.log.runs_then(Status.FAILURE, at_least=20)
    assert run.reason == "place cup: no surface within 12 cm along (0.0, 0.0, -1.0)"
    assert not run.check.ok and run.check.reason == "no contact with a surface"
