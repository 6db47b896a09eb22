"""The example out-of-tree task plugin (plugins/lfo_bt_pour): registered like a third
party's, it validates, brings its verbs, and its task model runs in MuJoCo."""

from __future__ import annotations

import importlib
import sys

import pytest

from conftest import ROOT
from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry, make_plugin_manager
from lfo_bt.verbs import find_verbs, gmr_sequences

POUR = ROOT / "plugins" / "lfo_bt_pour"


@pytest.fixture(scope="module")
def registry():
    """The installed plugins plus lfo_bt_pour — whether or not it was pip-installed."""
    sys.path.insert(0, str(POUR))
    try:
        plugin = importlib.import_module("lfo_bt_pour").plugin
        reg = get_registry()
        if "pour" not in reg.tasks:
            reg = make_plugin_manager(extra=[plugin])
        yield reg
    finally:
        sys.path.remove(str(POUR))


def test_pour_is_a_task_with_verbs(registry):
    spec = registry.task("pour")
    assert (spec.start.value, spec.end.value) == ("NC", "NC")
    matches = find_verbs("Pour out the cup.", registry)
    assert ["grasp", "PC-NC", "pour", "NC-PC", "release"] in gmr_sequences(matches, registry)


@pytest.mark.sim
def test_pour_example_runs(registry):
    doc = load_task_model(POUR / "examples" / "pour-cup.json", registry)
    backend = registry.backend("mujoco")("kitchen", seed=1, randomize=True)
    ex = execute(doc, backend, display="quiet", registry=registry)
    assert ex.result.outcome == "success", ex.result.reason
    tilts = {n["name"]: n for n in ex.report["nodes"]}
    assert tilts["pour"]["status"] == "SUCCESS"
    cup = ex.report["world"]["objects"]["cup"]
    assert cup["tilt_deg"] < 15  # tilted, poured, back upright and put down
