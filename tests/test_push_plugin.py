"""The second example out-of-tree task plugin (plugins/lfo_bt_push): a non-prehensile push.

Registered like a third party's: its operation has no grasp and no release and validates
(a malformed one is refused with its JSON path), the tree guards it with a contact
condition, the cup is pushed 10 cm in MuJoCo, and a demonstration from the plugin's own
demonstrator goes through ``lfo-bt synth``, ``encode``, ``show`` and ``run`` with the plugin
*installed* (its entry point found by lfo-bt's discovery, as after ``pip install``)."""

from __future__ import annotations

import copy
import importlib
import json
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import ROOT
from lfo_bt.decoder.builder import build_tree
from lfo_bt.decoder.guards import ContactGuard, HoldingGuard
from lfo_bt.errors import BadInput
from lfo_bt.model.taskmodel import load_task_model, validate_document
from lfo_bt.plugins import get_registry, make_plugin_manager
from lfo_bt.scene import load_environment
from lfo_bt.synth import demonstrators, synthesize
from lfo_bt.verbs import find_verbs, gmr_sequences

PUSH = ROOT / "plugins" / "lfo_bt_push"
EXAMPLE = PUSH / "examples" / "push-cup.json"


@pytest.fixture(scope="module")
def registry():
    """The installed plugins plus lfo_bt_push — whether or not it was pip-installed."""
    sys.path.insert(0, str(PUSH))
    try:
        plugin = importlib.import_module("lfo_bt_push").plugin
        reg = get_registry()
        if "push" not in reg.tasks:
            reg = make_plugin_manager(extra=[plugin])
        yield reg
    finally:
        sys.path.remove(str(PUSH))


@pytest.fixture(scope="module")
def example() -> dict:
    return json.loads(EXAMPLE.read_text())


def test_push_needs_no_grasp_and_answers_its_verbs_on_free_objects(registry):
    spec = registry.task("push")
    assert not spec.prehensile and (spec.start.value, spec.end.value) == ("PC", "PC")
    kitchen = load_environment("kitchen")
    for text in ("Push the red cup to the left.", "Slide the cup over.", "Shove the cup."):
        assert gmr_sequences(find_verbs(text, registry), registry, target="free") == [["grasp", "push", "release"]], text
    assert ["grasp", "push", "release"] not in gmr_sequences(find_verbs("Push the drawer closed.", registry), registry,
                                                              target="prismatic")
    assert kitchen.articulation("drawer")  # the scoping above is the kitchen's drawer's kind


def test_a_push_operation_validates_without_grasp_or_release(registry, example):
    doc = validate_document(example, "push-cup.json", registry)
    assert [t.type for t in doc.operations[0].tasks] == ["push"]
    assert doc.operations[0].tasks[0].skill.distance == pytest.approx(0.10)


@pytest.mark.parametrize("edit,path,words", [
    # a push inside a grasp … release operation
    (lambda op: op["tasks"].__setitem__(slice(0, 0), [{"type": "grasp", "skill": {"object": "cup", "hand": "right", "location": "table-top"}}]),
     "operations[0].tasks[0].type", "no grasp"),
    # a task that needs a held object next to the push
    (lambda op: op["tasks"].append({"type": "NC-PC", "skill": {"axis": [0, 0, -1]}}), "operations[0].tasks[1].type", "separate operations"),
    # a direction out of the table's plane
    (lambda op: op["tasks"][0]["skill"].__setitem__("direction", [0, 0.6, 0.8]), "operations[0].tasks[0].skill.direction", "surface"),
    # no distance
    (lambda op: op["tasks"][0]["skill"].pop("distance"), "operations[0].tasks[0].skill.distance", "required"),
])
def test_a_malformed_push_operation_is_refused_with_its_json_path(registry, example, edit, path, words):
    bad = copy.deepcopy(example)
    edit(bad["operations"][0])
    with pytest.raises(BadInput) as e:
        validate_document(bad, "push-cup.json", registry)
    assert any(p == path and words in m for p, m in e.value.problems), e.value.problems


def test_the_tree_guards_a_push_with_contact_not_grip(registry, example):
    doc = validate_document(example, "push-cup.json", registry)
    context = SimpleNamespace(dt=0.01, record_failure=lambda *a: None)
    root = build_tree(doc, context, registry)
    nodes = list(root.iterate())
    names = [n.name for n in nodes]
    assert "grasp" not in names and "release" not in names
    assert any(isinstance(n, ContactGuard) and n.name == "cup supported, upright" for n in nodes)
    assert not any(type(n) is HoldingGuard for n in nodes)
    assert names.index("precondition: cup in table-top, right hand free") < names.index("push") < names.index("push done?")


def test_the_plugin_demonstrates_its_own_task(registry):
    assert "push-cup" in demonstrators(registry)
    syn = synthesize("push-cup", load_environment("kitchen"), seed=2, registry=registry)
    truth = syn.truth["skills"]["push"]
    assert syn.truth["sequence"] == ["push"] and 0.08 <= truth["distance"] <= 0.14
    track = np.asarray(syn.recording["lfo_bt"]["object_tracks"][0]["positions"])
    assert len(track) == syn.truth["frames"] and "push" not in json.dumps(syn.recording["lfo_bt"])


# --- MuJoCo ------------------------------------------------------------------------------------


def _installed(tmp_path) -> dict[str, str]:
    """An environment in which lfo_bt_push is installed as pip installs it: its package on the
    path, and a dist-info whose ``lfo_bt`` entry point lfo-bt's discovery finds."""
    info = tmp_path / "site" / "lfo_bt_push-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: lfo-bt-push\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text("[lfo_bt]\npush = lfo_bt_push:plugin\n")
    path = os.pathsep.join(p for p in (str(info.parent), str(PUSH), os.environ.get("PYTHONPATH", "")) if p)
    return dict(os.environ, PYTHONPATH=path, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))


def _target(registry, seed: int, skill) -> np.ndarray:
    """Where the cup must end: its start in this reset (read from a fresh reset) + distance · direction."""
    w = registry.backend("mujoco")("kitchen", seed=seed, randomize=True).world()
    return np.asarray(w.objects[skill.object].position) + skill.distance * np.asarray(skill.direction)


@pytest.mark.sim
def test_an_open_hand_pushes_the_cup_10_cm(registry):
    from lfo_bt.decoder import execute

    doc = load_task_model(EXAMPLE, registry)
    skill = doc.operations[0].tasks[0].skill
    target = _target(registry, 3, skill)
    ex = execute(doc, registry.backend("mujoco")("kitchen", seed=3, randomize=True), display="quiet", registry=registry)
    assert ex.result.outcome == "success", ex.result.reason
    cup = ex.report["world"]["objects"]["cup"]
    assert np.linalg.norm((np.asarray(cup["position"]) - target)[:2]) < 0.02
    assert cup["tilt_deg"] < 15
    assert not any("cup" in h["contacts"] for h in ex.report["world"]["hands"].values())


@pytest.mark.sim
def test_synth_encode_show_run_round_trip_through_the_installed_plugin(tmp_path, registry):
    """The CLI verbs see the installed plugin (``synth`` its demonstrator, ``encode`` its daemon,
    ``show`` its units); the encoded model then runs in MuJoCo elsewhere than it was shown."""
    from lfo_bt.decoder import execute

    env = _installed(tmp_path)

    def lfo(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "lfo_bt", *args], capture_output=True, text=True, timeout=600, env=env)

    demo, model = tmp_path / "d.json", tmp_path / "t.json"
    syn = lfo("synth", "push-cup", "--seed", "3", "-o", str(demo))
    assert syn.returncode == 0 and "→ push" in syn.stdout, syn.stderr
    enc = lfo("encode", str(demo), "-o", str(model))
    assert enc.returncode == 0, enc.stderr
    assert "distance" in enc.stdout and " m" in enc.stdout  # the summary shows the skill with its units
    shown = lfo("show", str(model))
    assert shown.returncode == 0 and "distance = " in shown.stdout and " m" in shown.stdout, shown.stderr
    doc = load_task_model(model, registry)
    assert [t.type for t in doc.operations[0].tasks] == ["push"]
    skill = doc.operations[0].tasks[0].skill
    assert (skill.object, skill.hand) == ("cup", "right") and 0.07 < skill.distance < 0.15
    target = _target(registry, 4, skill)
    ex = execute(doc, registry.backend("mujoco")("kitchen", seed=4, randomize=True), display="quiet", registry=registry)
    assert ex.result.outcome == "success", ex.result.reason
    cup = ex.report["world"]["objects"]["cup"]
    assert np.linalg.norm((np.asarray(cup["position"]) - target)[:2]) < 0.02
    assert cup["tilt_deg"] < 15


def test_synth_lists_what_it_can_demonstrate_and_refuses_the_rest(capsys):
    from lfo_bt.cli import main

    assert main(["synth", "--list"]) == 0
    out = capsys.readouterr().out
    assert "pick-carry-place-cup" in out and "built in" in out
    assert main(["synth"]) == 2 and "--list" in capsys.readouterr().err
