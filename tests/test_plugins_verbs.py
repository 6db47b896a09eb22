"""The plugin registry and the verb knowledge base (Table III)."""

from __future__ import annotations

import pytest

from lfo_bt import hookimpl
from lfo_bt.errors import UnknownPlugin
from lfo_bt.model.skills import WaypointsSkill
from lfo_bt.model.states import TASK_TYPES, ContactState
from lfo_bt.model.taskmodel import validate_document
from lfo_bt.plugins import get_registry, make_plugin_manager
from lfo_bt.tasks import TaskPlugin, TaskSpec
from lfo_bt.verbs import find_verbs, gmr_sequences, knowledge_base, lemmatize

TABLE_III = {
    ("PC-NC", "NC-NC"): "take remove pick lift raise",
    ("NC-NC", "NC-PC"): "put click lay restore weigh chop place slice cut press",
    ("PC-PC",): "mop burnish wipe polish vacuum scratch buff sweep rub scrub dust paint scrape",
    ("NC-NC",): "dip soak carry spray mix pour stir shake tilt hold",
    ("PC-NC", "NC-NC", "NC-PC"): "move bring flip fold",
    ("OP-PR", "PR-PR"): "pull twist turn plug open",
    ("OR-RV", "RV-RV"): "pull twist turn plug open",
    ("PR-PR", "PR-OP"): "cover",
    ("RV-RV", "RV-OR"): "cover",
    ("grasp",): "grab",
    ("release",): "drop fall",
}


def test_all_twelve_task_types_are_plugins():
    reg = get_registry()
    assert set(TASK_TYPES) <= set(reg.tasks)
    for t in TASK_TYPES:
        spec = reg.task(t)
        if "-" in t:
            assert (spec.start.value, spec.end.value) == tuple(t.split("-"))
        assert reg.plugin(t).spec is spec


def test_table_iii_all_51_verbs_with_their_sequences():
    kb = knowledge_base()
    verbs = {v for words in TABLE_III.values() for v in words.split()}
    assert len(verbs) == 51
    for seq, words in TABLE_III.items():
        for verb in words.split():
            assert seq in kb[verb][0], (verb, seq)


def test_unknown_task_type_lists_known_ones():
    with pytest.raises(UnknownPlugin, match="unknown task type 'NC-XX'.*PC-NC"):
        get_registry().task("NC-XX")


class _Declared(TaskPlugin):
    """A plugin declared in a module with no daemon.py / behaviour.py beside it."""

    spec = TaskSpec(type="DECL-ONLY", start=ContactState.NC, end=ContactState.NC, skill_model=WaypointsSkill)


def test_a_missing_half_says_what_is_missing():
    plugin = _Declared()
    assert plugin.implemented() == {"daemon": False, "behaviour": False}
    with pytest.raises(NotImplementedError, match="DECL-ONLY: the plugin has no behaviour"):
        plugin.behaviour(None, None)
    with pytest.raises(NotImplementedError, match="DECL-ONLY: the plugin has no daemon"):
        plugin.encode(None, None)


def test_every_built_in_task_has_its_daemon_and_behaviour():
    reg = get_registry()
    for t in TASK_TYPES:
        assert reg.plugin(t).implemented() == {"daemon": True, "behaviour": True}, t


@pytest.mark.parametrize(
    "word,lemma",
    [("picked", "pick"), ("opens", "open"), ("wiping", "wipe"), ("carried", "carry"), ("dropped", "drop"),
     ("laid", "lay"), ("placing", "place"), ("Took", "take"), ("scrubbing", "scrub"), ("pushes", "pushes")],
)
def test_lemmatizer(word, lemma):
    assert lemmatize(word) == lemma


def test_pick_and_place_merges_into_one_gmr_sequence():
    m = find_verbs("Pick up a red cup and place it on the shelf.")
    assert [x.lemma for x in m] == ["pick", "place"]
    assert gmr_sequences(m) == [["grasp", "PC-NC", "NC-NC", "NC-PC", "release"]]


def test_open_is_ambiguous_until_the_trajectory_decides():
    seqs = gmr_sequences(find_verbs("Open the fridge."))
    assert ["grasp", "OP-PR", "PR-PR", "release"] in seqs and ["grasp", "OR-RV", "RV-RV", "release"] in seqs


class _Pour(TaskPlugin):
    spec = TaskSpec(type="POUR-TEST", start=ContactState.NC, end=ContactState.NC, skill_model=WaypointsSkill, verbs={"decant": (("POUR-TEST",),)})


def test_third_party_task_registers_validates_and_brings_verbs():
    reg = make_plugin_manager(extra=[_Pour()], load_entry_points=True)
    assert "POUR-TEST" in reg.tasks and "decant" in knowledge_base(reg)
    doc = {
        "instruction": "decant it",
        "operations": [{"tasks": [
            {"type": "grasp", "skill": {"object": "cup", "hand": "right", "location": "table-top"}},
            {"type": "PC-NC", "skill": {"axis": [0, 0, 1]}},
            {"type": "POUR-TEST", "skill": {"waypoints": [[0, 0, 1], [0, 0, 1.1]]}},
            {"type": "NC-PC", "skill": {"axis": [0, 0, -1]}},
            {"type": "release", "skill": {"location": "table-top"}},
        ]}],
    }
    assert validate_document(doc, registry=reg).operations[0].tasks[2].type == "POUR-TEST"


def test_a_broken_plugin_is_reported_not_fatal():
    class Broken:
        @hookimpl
        def lfo_bt_register_tasks(self, register):
            register("not a spec")

    reg = make_plugin_manager(extra=[Broken(), _Pour()], load_entry_points=False)
    assert "POUR-TEST" in reg.tasks
    assert any("not a TaskSpec" in why for _, why in reg.failures)
