"""PR-PR (slide a drawer), tick by tick on the fake backend: the demonstrated distance along
the rail, the drawer's measured travel ending the motion; a drawer that sticks on the way
stops it, and a direction off the rail is refused."""

from __future__ import annotations

from pathlib import Path

import pytest
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, make_task, run_task, run_tasks

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "open-drawer.json"


def _drawer_off_its_stop():
    grasp, detach, slide, _release = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen")
    assert all(r.succeeded for r in run_tasks(ctx, [grasp, detach]))
    return backend, ctx, slide


def test_the_drawer_slides_the_demonstrated_distance():
    backend, ctx, slide = _drawer_off_its_stop()
    start = backend.world().articulations["drawer"].value
    run = run_task(ctx, slide)
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.check.ok, run.check.reason
    a = backend.world().articulations["drawer"]
    # 18 cm demonstrated from 5.5 cm: held 5 mm short of the 20 cm stop
    assert run.outcome.target == pytest.approx(a.range[1] - 0.005)
    assert a.value >= start + 0.9 * (run.outcome.target - start)


def test_a_drawer_sticking_half_way_stops_the_slide():
    backend, ctx, slide = _drawer_off_its_stop()

    def stick(i, c) -> None:
        if c.world().articulations["drawer"].value > 0.10:
            backend.lock("drawer")

    run = run_task(ctx, slide, on_tick=stick)
    assert run.log.runs_then(Status.FAILURE, at_least=20)
    assert "the drawer does not follow the hand" in run.reason
    assert backend.world().articulations["drawer"].value == pytest.approx(0.10, abs=0.005)
    assert not run.check.ok


def test_a_direction_off_the_rail_is_refused():
    backend, ctx, _slide = _drawer_off_its_stop()
    run = run_task(ctx, make_task("PR-PR", origin=[0.34, -0.23, 0.83], axis=[0, 1, 0], distance=0.1, force=3.0))
    assert run.log.statuses == [Status.FAILURE]
    assert run.reason == "slide drawer: the demonstrated direction is 90° off the drawer's rail"
