"""RV-RV (turn a door), tick by tick on the fake backend: the demonstrated arc about the
hinge, the door's measured angle ending it; a door that sticks mid-swing stops it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, run_task, run_tasks

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "open-fridge.json"


def _door_off_its_stop():
    grasp, detach, turn, _release = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen")
    assert all(r.succeeded for r in run_tasks(ctx, [grasp, detach]))
    return backend, ctx, turn


def test_the_door_turns_the_demonstrated_angle():
    backend, ctx, turn = _door_off_its_stop()
    start = backend.world().articulations["fridge-door"].value
    angles = []
    run = run_task(ctx, turn, on_tick=lambda i, c: angles.append(c.world().articulations["fridge-door"].value))
    assert run.log.runs_then(Status.SUCCESS, at_least=200), run.reason
    assert run.check.ok, run.check.reason
    assert run.outcome.target == pytest.approx(start + turn.skill.angle)
    assert angles[-1] >= start + 0.9 * turn.skill.angle
    assert all(b >= a - 1e-3 for a, b in zip(angles, angles[1:]))  # it swung one way
    assert any("fridge-door" in m and "°/69°" in m for m in run.log.messages())  # progress shown on the way


def test_a_door_sticking_mid_swing_stops_the_turn():
    backend, ctx, turn = _door_off_its_stop()

    def stick(i, c) -> None:
        if c.world().articulations["fridge-door"].value > math.radians(30):
            backend.lock("fridge-door")

    run = run_task(ctx, turn, on_tick=stick)
    assert run.log.runs_then(Status.FAILURE, at_least=20)
    assert "the fridge-door does not follow the hand" in run.reason
    assert math.degrees(backend.world().articulations["fridge-door"].value) == pytest.approx(30, abs=1)
    assert not run.check.ok and run.check.reason.startswith("fridge-door at 30°")
