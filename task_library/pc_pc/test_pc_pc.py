"""PC-PC (wipe), tick by tick on the fake backend: the held sponge slides over the demonstrated
stroke while the admittance loop holds the modelled normal force against the table's
stiffness; the postcondition judges the force that was *felt* and the path covered."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

from lfo_bt.testing import example_tasks, fake_context, run_task

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "wipe-table.json"


def _held_sponge(force=None, **backend_options):
    grasp, wipe, _release = example_tasks(EXAMPLE)
    backend, ctx = fake_context("kitchen", force=force, **backend_options)
    assert run_task(ctx, grasp).succeeded
    return backend, ctx, wipe


@pytest.mark.parametrize("force", [None, 8.0])  # the model's 5 N, and --force 8
def test_wipe_holds_the_force_along_the_stroke(force):
    backend, ctx, wipe = _held_sponge(force)
    target = force or wipe.skill.force
    start = backend.world().objects["sponge"].position.copy()
    felt, path = [], []

    def probe(i, c) -> None:
        w = c.world()
        felt.append(sum(w.object_contacts["sponge"].values()))
        path.append(w.objects["sponge"].position.copy())

    run = run_task(ctx, wipe, on_tick=probe)
    assert run.log.runs_then(Status.SUCCESS, at_least=200), run.reason
    assert run.check.ok, run.check.reason
    o = run.outcome
    assert o.target_N == target and o.force_in_band >= 0.9 and o.coverage >= 0.9
    assert o.force_median_N == pytest.approx(target, rel=0.1)
    assert np.median(felt[len(felt) // 3:]) == pytest.approx(target, rel=0.2)  # what the table felt, not what was asked
    path = np.asarray(path)
    assert np.ptp(path[:, 1]) > 0.04  # the sponge went along the stroke ...
    assert np.all(np.abs(path[:, 2] - start[2]) < 1e-6)  # ... on the table, never lifted off it (the grasp left it 2e-8 m above)
    assert backend.world().hands["left"].thumb_and_finger("sponge")


def test_a_surface_too_soft_for_the_force_fails_the_wipe():
    # 3 cm of press give 0.3 N, on top of the 1.96 N of the sponge's weight the fake's table bears
    backend, ctx, wipe = _held_sponge(surface_stiffness_n_per_m=10.0)
    run = run_task(ctx, wipe)
    assert run.status == Status.SUCCESS  # the stroke was made ...
    assert not run.check.ok  # ... without the force
    assert run.check.reason.startswith("force within ±50 % of 5.0 N for 0% of the stroke")
    assert run.outcome.force_median_N < 2.5
