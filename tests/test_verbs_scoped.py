"""Installing a plugin never breaks a sentence that worked: verbs are scoped to what their
tasks act on (a free object, a revolute or prismatic articulation), and the detector reads
what the sentence names from the scene's environment model."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

from lfo_bt.plugins import make_plugin_manager
from lfo_bt.scene import load_environment
from lfo_bt.verbs import find_verbs, gmr_sequences, knowledge_base, named_target, target_kind

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def kitchen():
    return load_environment("kitchen")


def _example_plugin(name: str):
    """The out-of-tree example plugin ``plugins/<name>`` as users install it (its package's
    ``plugin`` object, the one its entry point names) -- whether or not it was pip-installed.
    Its verbs (*push*, *slide*, *shove* for push) are the ones that broke "Push the drawer
    closed." before verbs were scoped (issue 12)."""
    sys.path.insert(0, str(ROOT / "plugins" / name))
    try:
        return importlib.import_module(name).plugin
    finally:
        sys.path.remove(str(ROOT / "plugins" / name))


def _builtin_plugins() -> list:
    """Every built-in task plugin (``task_library/<pkg>``), as its entry point names it."""
    pkgs = sorted(d.name for d in (ROOT / "task_library").iterdir() if (d / "behaviour.py").exists())
    return [importlib.import_module(f"task_library.{pkg}").plugin for pkg in pkgs]


@pytest.fixture(scope="module")
def registries():
    """The built-in tasks alone, and with the example plugins pour and push installed too
    (built from the plugin objects, so a pip-installed pour or push cannot leak into the
    built-in registry and make the comparison vacuous)."""
    builtin = _builtin_plugins()
    extra = [_example_plugin(f"lfo_bt_{t}") for t in ("pour", "push")]
    return (make_plugin_manager(extra=builtin, load_entry_points=False),
            make_plugin_manager(extra=builtin + extra, load_entry_points=False))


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
    assert {"pour", "push"} <= set(everything.tasks) and not {"pour", "push"} & set(builtin.tasks)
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
