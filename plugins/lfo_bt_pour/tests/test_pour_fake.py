"""pour, tick by tick on the fake backend: the held cup tilts about the axis by the angle, is
held there, and comes back upright; the postcondition judges the tilt the cup really had.

The plugin needs no install for this: it is put on the path and added to the registry
(``lfo_bt.testing.registry_with``), as a plugin author would while writing it.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, make_task, registry_with, run_task, run_tasks

HERE = Path(__file__).resolve().parents[1]
EXAMPLE = HERE / "examples" / "pour-cup.json"


@pytest.fixture(scope="module")
def registry():
    sys.path.insert(0, str(HERE))
    try:
        import lfo_bt_pour

        yield registry_with(lfo_bt_pour.plugin)
    finally:
        sys.path.remove(str(HERE))


def _lifted_cup(registry):
    grasp, lift, pour, *_ = example_tasks(EXAMPLE, registry=registry)
    backend, ctx = fake_context("kitchen")
    assert all(r.succeeded for r in run_tasks(ctx, [grasp, lift], registry))
    return backend, ctx, pour


def test_pour_tilts_the_cup_holds_it_and_brings_it_back(registry):
    backend, ctx, pour = _lifted_cup(registry)
    tilts = []
    run = run_task(ctx, pour, registry, on_tick=lambda i, c: tilts.append(c.tilt_deg("cup")))
    assert run.log.runs_then(Status.SUCCESS, at_least=100), run.reason
    assert run.log.messages() == ["tilting cup", "pouring for 1.0 s", "tilting back"]
    assert run.check.ok, run.check.reason
    demonstrated = math.degrees(pour.skill.angle)
    assert run.outcome.demonstrated_deg == pytest.approx(demonstrated)
    assert max(tilts) == pytest.approx(demonstrated, abs=2)  # the cup turned with the hand
    held_tilted = sum(1 for t in tilts if t > demonstrated - 2) * ctx.dt
    assert held_tilted >= pour.skill.hold  # and stayed tilted for the hold
    assert tilts[-1] < 3 and backend.holding("left") == "cup"


def test_pouring_with_nothing_in_hand_fails(registry):
    backend, ctx = fake_context("kitchen")
    run = run_task(ctx, make_task("pour", registry=registry, axis=[1, 0, 0], angle=1.0), registry)
    assert run.log.statuses == [Status.FAILURE] and run.reason == "pour: nothing in hand"
    assert not run.check.ok and run.check.reason == "no object in hand after pouring"
