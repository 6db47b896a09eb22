"""PC-NC (pick up), tick by tick on the fake backend: the held object leaves its surface
along the axis by the transition's travel; the postcondition measures the rise."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from lfo_bt.skills import TRANSITION_TRAVEL_M
from lfo_bt.testing import fake_context, make_task, run_task

CUP = {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}
LIFT = {"axis": [0, 0, 1], "force": 2.0}


def _held_cup():
    backend, ctx = fake_context("kitchen")
    assert run_task(ctx, make_task("grasp", **CUP)).succeeded
    return backend, ctx


def test_pick_up_lifts_the_cup_off_the_table():
    backend, ctx = _held_cup()
    start = backend.world().objects["cup"].position.copy()
    run = run_task(ctx, make_task("PC-NC", **LIFT))
    assert run.log.runs_then(Status.SUCCESS, at_least=50), run.reason
    assert run.log.messages() == ["lift cup off"]
    assert run.check.ok, run.check.reason
    w = backend.world()
    rise = w.objects["cup"].position - start
    assert rise[2] == pytest.approx(TRANSITION_TRAVEL_M, abs=0.003) and np.linalg.norm(rise[:2]) < 0.003
    assert w.object_contacts["cup"] == {}  # off the table
    assert w.hands["left"].thumb_and_finger("cup")


def test_a_cup_knocked_from_the_hand_is_not_lifted():
    backend, ctx = _held_cup()
    backend.knock_out("left", at_s=ctx.time() + 0.3)
    run = run_task(ctx, make_task("PC-NC", **LIFT))
    assert run.status == Status.SUCCESS  # a position task: the tree's holding guard watches the grip ...
    assert not run.check.ok and run.check.reason == "cup lifted 0.0 cm"  # ... and the postcondition the cup


def test_the_force_limit_judges_a_running_mean():
    """PC-NC's guard (the articulation tasks' too): a 10 ms spike far over the limit is not a
    part that needs more; a pull held over force + 40 % is, and the reason names it."""
    from lfo_bt.skills import ForceLimit

    dt = 1 / 125
    lim = ForceLimit("cup", 2.0)
    assert lim.limit_N == 2.8
    for k in range(60):  # 0.48 s at 1 N with one 10 N spike
        assert lim.update(10.0 if k == 30 else 1.0, k * dt) is None
    assert lim.measured_N < 2.8
    why = None
    for k in range(60, 120):  # then 4 N, held
        why = why or lim.update(4.0, k * dt)
    assert why is not None and why.startswith("the cup needs more than 2.8 N (limit 2 N + 40 %")
    assert lim.measured_N > 2.8
