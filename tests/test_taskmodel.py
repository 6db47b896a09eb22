"""The task-model document: what is refused (with a JSON path) and what round-trips."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfo_bt.errors import BadInput
from lfo_bt.model.bounds import MAX_HAND_FORCE_N
from lfo_bt.model.taskmodel import dump_document, load_task_model, validate_document

from conftest import EXAMPLES, MINIMAL


def problems(data) -> list[tuple[str, str]]:
    with pytest.raises(BadInput) as info:
        validate_document(data, "t.json")
    return info.value.problems


def test_minimal_document_validates(minimal_doc):
    doc = validate_document(minimal_doc)
    assert [t.type for t in doc.operations[0].tasks] == ["grasp", "PC-NC", "NC-NC", "NC-PC", "release"]
    assert doc.operations[0].tasks[0].skill.object == "cup"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.json")), ids=lambda p: p.name)
def test_examples_validate(path):
    doc = load_task_model(path)
    assert doc.operations and all(op.tasks[0].type == "grasp" and op.tasks[-1].type == "release" for op in doc.operations)
    assert all(t.posture and t.posture.frames for op in doc.operations for t in op.tasks), "examples carry postures"


def test_missing_release(minimal_doc):
    del minimal_doc["operations"][0]["tasks"][-1]
    assert problems(minimal_doc) == [("operations[0].tasks", "the operation does not end with 'release' (its last task is 'NC-PC')")]


def test_broken_chain(minimal_doc):
    tasks = minimal_doc["operations"][0]["tasks"]
    tasks[1], tasks[3] = tasks[3], tasks[1]  # NC-PC before PC-NC
    paths = [p for p, _ in problems(minimal_doc)]
    assert "operations[0].tasks[1].type" in paths and "operations[0].tasks[2].type" in paths


def test_non_unit_axis(minimal_doc):
    minimal_doc["operations"][0]["tasks"][1]["skill"]["axis"] = [0, 0, 2]
    [(path, msg)] = problems(minimal_doc)
    assert path == "operations[0].tasks[1].skill.axis" and msg.startswith("not a unit vector")


def test_nan_in_waypoint(minimal_doc):
    minimal_doc["operations"][0]["tasks"][2]["skill"]["waypoints"][1][2] = math.nan
    [(path, msg)] = problems(minimal_doc)
    assert path == "operations[0].tasks[2].skill.waypoints[1][2]" and "finite" in msg


def test_unknown_task_type(minimal_doc):
    minimal_doc["operations"][0]["tasks"][2]["type"] = "NC-XX"
    [(path, msg)] = problems(minimal_doc)
    assert path == "operations[0].tasks[2].type" and "unknown task type 'NC-XX'" in msg


def test_unknown_posture_direction(minimal_doc):
    minimal_doc["operations"][0]["tasks"][0]["posture"] = {
        "frames": [{"t": 0.0, "right_upper_arm": "up-high", "right_forearm": "forward-low", "left_upper_arm": "place-low", "left_forearm": "place-low"}]
    }
    [(path, msg)] = problems(minimal_doc)
    assert path == "operations[0].tasks[0].posture.frames[0].right_upper_arm" and "right-forward-high" in msg


def test_unknown_field_is_refused(minimal_doc):
    minimal_doc["operations"][0]["tasks"][1]["skill"]["axsi"] = [0, 0, 1]
    assert any(p == "operations[0].tasks[1].skill.axsi" for p, _ in problems(minimal_doc))


def test_wrong_schema_version(minimal_doc):
    minimal_doc["schema_version"] = "9.0"
    [(path, msg)] = problems(minimal_doc)
    assert path == "schema_version" and "9.0" in msg


@pytest.mark.parametrize("text", ["not json at all", '{"schema_version": "1.0", "operations": [', ""])
def test_not_json_names_file_and_place(write_json, text):
    p = write_json(text)
    with pytest.raises(BadInput) as info:
        load_task_model(p)
    assert str(p) in str(info.value) and "not valid JSON" in str(info.value) and "line" in str(info.value)


# --- round trip ------------------------------------------------------------------------------

finite = st.floats(min_value=-5, max_value=5, allow_nan=False, allow_infinity=False)
points = st.lists(st.tuples(finite, finite, finite), min_size=2, max_size=6)
unit_axes = st.tuples(finite, finite, finite).filter(lambda v: math.hypot(*v) > 1e-3).map(
    lambda v: tuple(x / math.hypot(*v) for x in v)
)
names = st.text(alphabet=st.characters(codec="utf-8", categories=("L", "N", "Pd")), min_size=1, max_size=12)


@st.composite
def documents(draw) -> dict:
    doc = json.loads(json.dumps(MINIMAL))
    tasks = doc["operations"][0]["tasks"]
    tasks[0]["skill"]["object"] = draw(names)
    tasks[0]["skill"]["hand"] = draw(st.sampled_from(["right", "left"]))
    tasks[1]["skill"]["axis"] = list(draw(unit_axes))
    tasks[1]["skill"]["force"] = draw(st.floats(min_value=0, max_value=MAX_HAND_FORCE_N))
    tasks[2]["skill"]["waypoints"] = [list(p) for p in draw(points)]
    tasks[3]["skill"]["axis"] = list(draw(unit_axes))
    tasks[4]["skill"]["location"] = draw(names)
    doc["instruction"] = draw(st.text(max_size=40))
    return doc


@settings(max_examples=60, deadline=None)
@given(documents())
def test_valid_documents_round_trip_unchanged(data):
    doc = validate_document(data)
    text = dump_document(doc)
    again = validate_document(json.loads(text))
    assert again == doc
    assert dump_document(again) == text
