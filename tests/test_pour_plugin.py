"""The example out-of-tree task plugin (plugins/lfo_bt_pour): registered like a third
party's, it validates, brings its verbs, and its task model runs in MuJoCo."""

from __future__ import annotations

import importlib
import math
import sys

import pytest

from conftest import ROOT
from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry, make_plugin_manager
from lfo_bt.verbs import find_verbs, gmr_sequences

POUR = ROOT / "plugins" / "lfo_bt_pour"
sys.path.insert(0, str(POUR))
from lfo_bt_pour import TILT_REACHED  # noqa: E402  (the plugin is not necessarily pip-installed)

sys.path.remove(str(POUR))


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
    demonstrated = math.degrees(next(t for t in doc.operations[0].tasks if t.type == "pour").skill.angle)
    backend = registry.backend("mujoco")("kitchen", seed=1, randomize=True)
    tilt: list[tuple[str | None, float]] = []  # (running task, the cup's tilt) every control period, from MuJoCo

    def watch(ctx) -> None:
        tilt.append((ctx.running.name if ctx.running is not None else None, ctx.tilt_deg("cup")))

    ex = execute(doc, backend, display="quiet", registry=registry, on_cycle=watch)
    assert ex.result.outcome == "success", ex.result.reason
    tilts = {n["name"]: n for n in ex.report["nodes"]}
    assert tilts["pour"]["status"] == "SUCCESS"
    # the cup really tilted, to what was demonstrated (the postcondition's threshold) ...
    most = max(d for _, d in tilt)
    assert most >= TILT_REACHED * demonstrated, (most, demonstrated)
    assert most <= demonstrated + 15
    # ... while pouring, not before
    assert max(d for name, d in tilt if name is not None and not name.startswith("pour")) < 20
    cup = ex.report["world"]["objects"]["cup"]
    assert cup["tilt_deg"] < 15  # tilted, poured, back upright and put down


class _Held:
    """Just enough of a decoder context for the pour postcondition: the hand holds the cup,
    which now stands at ``tilt`` degrees."""

    active_hand = "left"

    def __init__(self, tilt: float):
        self.tilt = tilt

    def held_object(self, side):
        return "cup"

    def tilt_deg(self, obj, world=None):
        return self.tilt


@pytest.mark.parametrize("max_tilt,after,ok", [(66.0, 3.0, True), (5.0, 3.0, False), (0.0, 0.0, False),
                                               (66.0, 40.0, False)])
def test_pour_postcondition_requires_the_demonstrated_tilt(registry, max_tilt, after, ok):
    """A pour that never tilts (or tilts a little) fails; so does one that stays tilted."""
    from lfo_bt_pour.behaviour import PourOutcome

    task = load_task_model(POUR / "examples" / "pour-cup.json", registry).operations[0].tasks[2]
    check = registry.plugin("pour").postcondition(task, None, _Held(after), PourOutcome(max_tilt, 68.75))
    assert bool(check.ok) is ok, check
    assert not registry.plugin("pour").postcondition(task, None, _Held(0.0), None).ok  # the pour never ran
