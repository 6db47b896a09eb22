"""PC-PC wipe in MuJoCo: the left hand grasps the sponge, slides it over the table along the
demonstrated path pressing with the modelled normal force (measured between sponge and
table), and lets go of it on the wipe area."""

from __future__ import annotations

import pytest

from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry

from conftest import EXAMPLES

pytestmark = pytest.mark.sim


def test_wipe_holds_the_force_and_covers_the_path():
    # seed 2 with the person's postures (the example's since 2026-12-17): PC-PC's old integral-only
    # force loop held the force in band for 73 % of this stroke; the PI loop 94 %.  The postcondition
    # asks 80 %; 90 % here keeps the margin the example's landing rests on (issue 14 item 4)
    doc = load_task_model(EXAMPLES / "wipe-table.json")
    assert "postures from a synthetic person" in doc.provenance.notes
    backend = get_registry().backend("mujoco")("kitchen", seed=2, randomize=True)
    ex = execute(doc, backend, display="quiet")
    stats = ex.report["notes"]["wipe"]
    assert stats["target_N"] == pytest.approx(5.0)
    assert stats["force_in_band"] >= 0.9, stats
    assert stats["coverage"] >= 0.8, stats
    assert ex.report["outcome"] == "success", ex.report["reason"]
    # the flat grasp leaves the resting sponge where it lies, the release where it was let go (issue 12)
    notes = ex.report["notes"]
    assert notes["grasp"][0]["object"] == "sponge" and notes["grasp"][0]["moved_m"] <= 0.010, notes["grasp"]
    assert notes["release"][-1]["object"] == "sponge" and notes["release"][-1]["moved_m"] < 0.005, notes["release"]
