"""push, tick by tick on the fake backend.

The fake does not model pushing (an open hand passes through objects there), so these tests
check the behaviour's logic, not the physics: with nothing moving, the push must fail and
say so; with a scripted contact (the test moves the cup ahead of the palm, as a push would),
the behaviour must stop on the cup's *measured* displacement, back off, and leave a
postcondition that judges where the cup really is.  The MuJoCo run is in
``tests/test_push_plugin.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

from lfo_bt.skills import PALM_NORMAL
from lfo_bt.testing import example_tasks, fake_context, make_task, registry_with, run_task

HERE = Path(__file__).resolve().parents[1]
EXAMPLE = HERE / "examples" / "push-cup.json"


@pytest.fixture(scope="module")
def registry():
    sys.path.insert(0, str(HERE))
    try:
        import lfo_bt_push

        yield registry_with(lfo_bt_push.plugin)
    finally:
        sys.path.remove(str(HERE))


def _contact_point(world, side: str) -> np.ndarray:
    """Where the cup's centre is when it touches the palm (the behaviour's contact point)."""
    from lfo_bt_push.behaviour import CONTACT_ALONG_M, CONTACT_OFF_M

    T = world.palms[side]
    return T[:3, :3] @ np.array([CONTACT_ALONG_M, CONTACT_OFF_M * PALM_NORMAL[side][1], 0.0]) + T[:3, 3]


def test_an_open_hand_that_moves_nothing_fails_saying_so(registry):
    (push,) = example_tasks(EXAMPLE, registry=registry)
    backend, ctx = fake_context("kitchen")
    start = np.asarray(ctx.world().objects["cup"].position)
    run = run_task(ctx, push, registry)
    assert run.log.runs_then(Status.FAILURE, at_least=50)
    assert "cup moved 0.0 cm of 10.0 cm (no contact?)" in run.reason
    assert run.log.messages()[:3] == ["left hand out of the way", "behind cup", "pushing cup 10 cm"]
    assert not run.check.ok and run.check.reason == "the push did not run"
    assert np.allclose(ctx.world().objects["cup"].position, start) and ctx.world().hands["right"].closure < 0.05


def test_the_push_stops_on_the_measured_displacement_and_backs_off(registry):
    (push,) = example_tasks(EXAMPLE, registry=registry)
    s = push.skill
    d = np.asarray(s.direction, float)
    backend, ctx = fake_context("kitchen")
    start = np.asarray(ctx.world().objects["cup"].position)
    ahead: list[float] = []

    def scripted_contact(i, c) -> None:  # the palm's face carries the cup along d once it reaches it
        w = c.world()
        cup = np.asarray(w.objects["cup"].position)
        lead = float((_contact_point(w, "right") - cup) @ d)
        if lead > 0:
            backend.move_object("cup", cup + lead * d)
        ahead.append(float((_contact_point(w, "right") - start) @ d))

    run = run_task(ctx, push, registry, on_tick=scripted_contact)
    assert run.succeeded, run.reason
    assert run.log.messages()[-1] == "backing off"
    moved = float((np.asarray(ctx.world().objects["cup"].position) - start) @ d)
    assert s.distance - 0.01 < moved < s.distance + 0.015  # stopped on the cup, not on the hand's plan
    assert max(ahead) < s.distance + 0.03  # the hand never went its planned overtravel (8 cm past)
    assert ahead[-1] < moved - 0.03  # and it backed off the cup
    out = run.outcome
    assert np.allclose(out.start, start) and np.allclose(out.target, start + s.distance * d)
    assert run.check.ok, run.check.reason


def test_a_push_moved_off_target_is_judged_from_the_world(registry):
    (push,) = example_tasks(EXAMPLE, registry=registry)
    d = np.asarray(push.skill.direction, float)
    backend, ctx = fake_context("kitchen")

    def scripted_contact(i, c) -> None:
        w = c.world()
        cup = np.asarray(w.objects["cup"].position)
        lead = float((_contact_point(w, "right") - cup) @ d)
        if lead > 0:
            backend.move_object("cup", cup + lead * d)

    run = run_task(ctx, push, registry, on_tick=scripted_contact)
    assert run.succeeded, run.reason
    cup = np.asarray(ctx.world().objects["cup"].position)
    backend.move_object("cup", cup + np.array([0.03, 0.0, 0.0]))  # someone slid it 3 cm aside afterwards
    ctx.step()
    from lfo_bt.testing import postcondition_for

    verdict = postcondition_for(push, ctx, run.behaviour, registry)
    assert not verdict.ok and "from its target" in verdict.reason


def test_pushing_with_a_full_hand_fails(registry):
    backend, ctx = fake_context("kitchen")
    ctx.held["right"] = "sponge"
    task = make_task("push", registry=registry, object="cup", hand="right", location="table-top", direction=[0, 1, 0], distance=0.1)
    run = run_task(ctx, task, registry)
    assert run.log.statuses == [Status.FAILURE] and "needs an open hand" in run.reason
