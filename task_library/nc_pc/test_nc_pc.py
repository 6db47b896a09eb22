"""NC-PC (place), tick by tick on the fake backend: the held object goes down along the axis
until its contact force with a surface is felt, then is pressed there with the force (the
model's, or ``--force``), measured within ±30 %; no surface within reach is a failure."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from lfo_bt.skills import CONTACT_FORCE_N, TRANSITION_TRAVEL_M, PressTrace, SurfaceContact, press_force
from lfo_bt.testing.fake_backend import GRAVITY_M_S2, OBJECT_MASS_KG
from lfo_bt.testing import fake_context, make_task, run_task, run_tasks

CUP = {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}
PLACE = {"axis": [0, 0, -1], "force": 2.0}


def _lifted_cup(force: float | None = None):
    backend, ctx = fake_context("kitchen", force=force)
    assert all(r.succeeded for r in run_tasks(ctx, [make_task("grasp", **CUP), make_task("PC-NC", axis=[0, 0, 1], force=2.0)]))
    return backend, ctx


def test_place_stops_on_the_felt_table():
    backend, ctx = _lifted_cup()
    forces = []
    run = run_task(ctx, make_task("NC-PC", **PLACE), on_tick=lambda i, c: forces.append(sum(c.world().object_contacts["cup"].values())))
    assert run.log.runs_then(Status.SUCCESS, at_least=20), run.reason
    assert run.check.ok, run.check.reason
    contact = run.outcome.contact
    assert isinstance(contact, SurfaceContact) and contact.on == ("table-top",)
    assert contact.force_N >= CONTACT_FORCE_N
    assert contact.moved_m == pytest.approx(TRANSITION_TRAVEL_M, abs=0.003)  # along the axis: down
    assert forces[0] == 0.0 and forces[-1] >= CONTACT_FORCE_N  # free in the air, then pressed on the table
    w = backend.world()
    assert w.objects["cup"].position[2] == pytest.approx(0.785) and w.hands["left"].thumb_and_finger("cup")


@pytest.mark.parametrize("override", [None, 4.5])
def test_place_presses_with_the_force(override):
    """The press (surface force minus the cup's weight, which the fake's table bears) is the
    model's 2 N, or ``--force``, within ±30 %; the report's record says both."""
    backend, ctx = _lifted_cup(force=override)
    task = make_task("NC-PC", **PLACE)
    run = run_task(ctx, task)
    assert run.check.ok, run.check.reason
    want = override if override is not None else PLACE["force"]
    press = run.outcome.press
    assert isinstance(press, PressTrace) and press.weight_N == pytest.approx(OBJECT_MASS_KG * GRAVITY_M_S2, rel=0.01)
    assert abs(press.median_N - want) <= 0.3 * want
    w = backend.world()
    assert press_force(w, "cup", PLACE["axis"], press.weight_N) == pytest.approx(want, rel=0.3)  # still pressed at the end
    assert sum(w.object_contacts["cup"].values()) == pytest.approx(want + press.weight_N, rel=0.3)
    rec = ctx.notes["forces"][id(task)]
    assert (rec.demonstrated_N, rec.commanded_N, rec.within) == (2.0, want, True) and rec.measured_N == press.median_N


def test_a_press_out_of_band_fails_the_place():
    """A surface too soft to push back within the press time (the hand runs out of travel)
    leaves the press short: the postcondition says so."""
    backend, ctx = _lifted_cup()
    backend.surface_stiffness_n_per_m = 20.0  # 2 N at 10 cm: far beyond the 3 cm press depth
    run = run_task(ctx, make_task("NC-PC", **PLACE))
    assert not run.check.ok and "pressed" in run.check.reason and "asked 2.0 ± 0.6 N" in run.check.reason


def test_no_surface_below_is_a_place_failure():
    backend, ctx = _lifted_cup()
    backend.remove_surface("table-top")  # the table is gone (the floor is 0.7 m down)
    run = run_task(ctx, make_task("NC-PC", **PLACE))
    assert run.log.runs_then(Status.FAILURE, at_least=20)
    assert run.reason == "place cup: no surface within 12 cm along (0.0, 0.0, -1.0)"
    assert not run.check.ok and run.check.reason == "no contact with a surface"
