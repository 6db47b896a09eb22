"""Installing a plugin never breaks a sentence that worked: verbs are scoped to what their
tasks act on (a free object, a revolute or prismatic articulation), and the detector reads
what the sentence names from the scene's environment model."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

from lfo_bt.model.skills import WaypointsSkill
from lfo_bt.model.states import ContactState
from lfo_bt.plugins import make_plugin_manager
from lfo_bt.scene import load_environment
from lfo_bt.tasks import TaskPlugin, TaskSpec
from lfo_bt.verbs import find_verbs, gmr_sequences, knowledge_base, named_target, target_kind

ROOT = Path(__file__).resolve().parents[1]


class _ThirdPartyPush(TaskPlugin):
    """A third party's open-hand push of a free object, declared with the verbs that broke
    "Push the drawer closed." before verbs were scoped (issue 12)."""

    spec = TaskSpec(type="push", start=ContactState.PC, end=ContactState.PC, skill_model=WaypointsSkill,
                    verbs={v: (("push",),) for v in ("push", "slide", "shove")}, applies_to=("free",))


@pytest.fixture(scope="module")
def kitchen():
    return load_environment("kitchen")


@pytest.fixture(scope="module")
def registries():
    builtin = make_plugin_manager()
    sys.path.insert(0, str(ROOT / "plugins" / "lfo_bt_pour"))
    try:
        pour = importlib.import_module("lfo_bt_pour").plugin
    finally:
        sys.path.pop(0)
    extra = [p for p in (pour,) if "pour" not in builtin.tasks] + [_ThirdPartyPush()]
    return builtin, make_plugin_manager(extra=extra)


def _sentences(builtin) -> list[str]:
    """Every verb of the built-in knowledge base on every kind of target, and the sentences
    the issue names."""
    out = ["Push the drawer closed.", "Slide the drawer open.", "Pick up a red cup and place it on the shelf.",
           "Open the fridge.", "Close the drawer.", "Wipe the table with the sponge.", "Shut the fridge door."]
    for verb in knowledge_base(builtin):
        for noun in ("cup", "drawer", "fridge door", "sponge"):
            out.append(f"{verb.capitalize()} the {noun}.")
    return out


def _chains(text: str, registry, env) -> list[list[str]]:
    kind = target_kind(named_target(text, env), env)
    return gmr_sequences(find_verbs(text, registry), registry, target=kind)


def test_every_sentence_that_chained_still_chains(registries, kitchen):
    builtin, everything = registries
    assert {"pour", "push"} <= set(everything.tasks)
    checked = 0
    for text in _sentences(builtin):
        before = _chains(text, builtin, kitchen)
        if not before:
            continue
        after = _chains(text, everything, kitchen)
        assert after and all(seq in after for seq in before), text  # new readings may join, none is lost
        checked += 1
    assert checked > 40  # the sweep really covered the knowledge base


def test_push_applies_to_free_objects_only(registries, kitchen):
    _, everything = registries
    assert any("push" in s for s in _chains("Push the cup to the left.", everything, kitchen))
    assert all("push" not in s for s in _chains("Push the drawer closed.", everything, kitchen))


def test_the_target_comes_from_the_scene(kitchen):
    assert (named_target("Open the fridge.", kitchen), target_kind("fridge-door", kitchen)) == ("fridge-door", "revolute")
    assert target_kind(named_target("Pull the drawers open.", kitchen), kitchen) == "prismatic"
    assert target_kind(named_target("Pick up the cup.", kitchen), kitchen) == "free"
    assert named_target("Open it.", kitchen) is None


def test_cli_verbs_scopes_by_the_scene(capsys):
    from lfo_bt.cli import main

    assert main(["verbs", "Close", "the", "drawer."]) == 0
    out = capsys.readouterr().out
    assert "target: drawer (prismatic)" in out and "GMR: grasp, PR-PR, PR-OP, release" in out and "RV-OR" not in out.split("target")[1]
