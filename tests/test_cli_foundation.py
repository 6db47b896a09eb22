"""The foundation CLI verbs, run as a user runs them: exit codes and messages."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import EXAMPLES


def lfo(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lfo_bt", *args], capture_output=True, text=True, timeout=120)


def test_plugins_lists_all_twelve_types_with_verbs():
    r = lfo("plugins")
    assert r.returncode == 0, r.stderr
    for t in ("grasp", "release", "NC-NC", "NC-PC", "PC-NC", "PC-PC", "OP-PR", "PR-OP", "PR-PR", "OR-RV", "RV-OR", "RV-RV"):
        assert t in r.stdout
    assert "wipe" in r.stdout and "open" in r.stdout and "grab" in r.stdout


def test_schema_is_a_json_schema():
    r = lfo("schema")
    assert r.returncode == 0
    schema = json.loads(r.stdout)
    assert schema["type"] == "object" and "operations" in schema["properties"]
    text = r.stdout
    assert "DetachingAxisSkill" in text and "ArcSkill" in text


def test_schema_accepts_examples():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(lfo("schema").stdout)
    for p in EXAMPLES.glob("*.json"):
        jsonschema.validate(json.loads(p.read_text()), schema)


def test_validate_examples_ok():
    files = sorted(str(p) for p in EXAMPLES.glob("*.json"))
    assert len(files) >= 4
    r = lfo("validate", *files)
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("ok ") == len(files)


def test_validate_bad_file_exit_2_with_json_path(tmp_path, minimal_doc):
    minimal_doc["operations"][0]["tasks"][1]["skill"]["axis"] = [0, 0.5, 0]
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(minimal_doc))
    r = lfo("validate", str(p))
    assert r.returncode == 2
    assert "ok " not in r.stdout
    assert f"{p}: operations[0].tasks[1].skill.axis: not a unit vector" in r.stderr


def test_validate_truncated_json(tmp_path):
    p = tmp_path / "cut.json"
    p.write_text((EXAMPLES / "pick-carry-place-cup.json").read_text()[:200])
    r = lfo("validate", str(p))
    assert r.returncode == 2 and "not valid JSON" in r.stderr and str(p) in r.stderr


def test_show_prints_tree_with_parameters():
    r = lfo("show", str(EXAMPLES / "open-fridge.json"))
    assert r.returncode == 0, r.stderr
    assert "RV-RV" in r.stdout and "radius = 0.354 m" in r.stdout and "angle = 60.0°" in r.stdout


def test_verbs():
    r = lfo("verbs", "Pick up a red cup and place it on the shelf.")
    assert r.returncode == 0
    assert r.stdout.index("'Pick'") < r.stdout.index("'place'")
    assert "GMR: grasp, PC-NC, NC-NC, NC-PC, release" in r.stdout


def test_verbs_unknown_exit_2():
    r = lfo("verbs", "juggle the cup")
    assert r.returncode == 2 and "juggle" in r.stderr


@pytest.mark.parametrize("verb", ["validate", "schema", "plugins", "show", "verbs"])
def test_help_on_every_verb(verb):
    r = lfo(verb, "--help")
    assert r.returncode == 0 and "usage" in r.stdout


def test_no_verb_is_usage_error():
    assert lfo().returncode == 2
    assert lfo("frobnicate").returncode == 2
