"""Property-based: whatever a mutated task model or recording holds, the CLI keeps its contract.

Exit 0, 1 or 2 — never a traceback — and a refusal (exit 2) names the file and the place in
it (a JSON path, ``line N`` of a CSV, or line and column of unparsable JSON).  Each document
is a valid one with one node replaced, deleted or added: a value of any JSON type, markup,
lone surrogates, NaN, a 5000-digit integer, arrays nested 100,000 deep.  Few examples each
(the CI budget), ``deadline=None`` (the machine is shared); ``test_hard_inputs.py`` holds
the named cases.
"""

from __future__ import annotations

import copy
import io
import json
import os
import re
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import EXAMPLES, MINIMAL, shared_data
from lfo_bt.cli import main

HUGE, DEEP = "__HUGE_NUMBER__", "__DEEP_NESTING__"
#: Examples per test; ``LFO_BT_FUZZ_EXAMPLES=500 pytest tests/test_fuzz_contract.py`` for a campaign.
EXAMPLES_PER_TEST = int(os.environ.get("LFO_BT_FUZZ_EXAMPLES", "25"))
FUZZ = settings(max_examples=EXAMPLES_PER_TEST, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: A place in a file, as a message names it: a JSON path, ``line N`` or ``line L, column C``.
SEGMENT = r'(?:\[\d+\]|\["(?:[^"\\]|\\.)*"\])'
PLACE = rf"(?:[A-Za-z_][\w-]*|{SEGMENT})(?:\.[\w-]+|{SEGMENT})*|line \d+(?:, column \d+)?|\(top level\)"

nasty_text = st.one_of(
    st.text(max_size=8),
    st.sampled_from(["[/]", "[/bold]", "[bold]x", "\ud800", "\udfff", "5", "true", "-1", "", "kitchen", "NaN", "\x00"]),
)
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2, 2), nasty_text, st.sampled_from([HUGE, DEEP, 1e308, -1e308, 1e6]),
)
json_values = st.recursive(
    scalars, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(nasty_text, inner, max_size=3), max_leaves=6
)


def paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path into a JSON value (keys and indices), breadth capped for big arrays."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += paths(v, (*prefix, k))
    elif isinstance(node, list):
        idx = list(range(len(node))) if len(node) <= 6 else [0, 1, 2, len(node) // 2, len(node) - 1]
        for i in idx:
            out += paths(node[i], (*prefix, i))
    return out


@st.composite
def mutations(draw, base: Any, where: list[tuple]) -> tuple[str, tuple]:
    """``base`` with one node replaced, deleted or (in a container) added; as JSON text."""
    doc = copy.deepcopy(base)
    path = draw(st.sampled_from(where))
    action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
    value = draw(json_values)
    if not path:
        doc = value
    else:
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        last = path[-1]
        if action == "delete":
            del parent[last]
        elif action == "add" and isinstance(parent[last], list):
            parent[last].insert(draw(st.integers(0, len(parent[last]))), value)
        elif action == "add" and isinstance(parent[last], dict):
            parent[last][draw(nasty_text)] = value
        else:
            parent[last] = value
    text = json.dumps(doc)
    text = text.replace(f'"{HUGE}"', "1" * 5000).replace(f'"{DEEP}"', "[" * 100_000 + "]" * 100_000)
    return text, path


def contract(argv: list[str], file: Path) -> int:
    """Run the CLI; assert exit 0/1/2, no traceback, and a refusal naming file and place."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main([str(a) for a in argv])  # an exception here is the traceback a user would see
    assert code in (0, 1, 2), (code, err.getvalue())
    if code == 2:
        lines = err.getvalue().splitlines()
        assert lines, "exit 2 without a message"
        assert lines[0].startswith("error: "), lines[0]
        for line in lines:  # one problem a line: "error: FILE: PLACE: message", then "FILE: PLACE: …"
            line = line.removeprefix("error: ")
            assert line.startswith(f"{file}: "), line
            rest = line[len(f"{file}: "):]
            assert re.match(rf"(?:{PLACE}): ", rest) or re.search(r"\(line \d+, column \d+\)$", rest), line
    return code


# --- task models: validate and show --------------------------------------------------------

TASK_MODELS = {"minimal": MINIMAL, "open-fridge": json.loads((EXAMPLES / "open-fridge.json").read_text())}
for _doc in TASK_MODELS.values():  # keep the posture frames few: mutations go where users write
    for _op in _doc["operations"]:
        for _t in _op["tasks"]:
            if "posture" in _t:
                _t["posture"]["frames"] = _t["posture"]["frames"][:2]


@pytest.mark.parametrize("name", list(TASK_MODELS))
@pytest.mark.parametrize("verb", ["validate", "show"])
def test_task_model_contract(tmp_path_factory, name, verb):
    base = TASK_MODELS[name]
    where = paths(base)
    folder = tmp_path_factory.mktemp("fuzz")

    @FUZZ
    @given(mutations(base, where))
    def check(case):
        text, _ = case
        f = folder / "model.json"
        f.write_text(text)
        contract([verb, f], f)

    check()


# --- recordings: Azure Kinect JSON (posture, encode) and Kinect v2 CSV (posture) ------------

@pytest.fixture(scope="module")
def azure_recording() -> dict:
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import synthesize

    rec = synthesize("pick-carry-place-cup", load_environment("kitchen"), seed=2, noise="none").recording
    return rec


@pytest.mark.parametrize("verb", ["posture", "encode"])
def test_azure_kinect_contract(tmp_path_factory, azure_recording, verb):
    where = [p for p in paths(azure_recording) if p[:1] != ("bone_list",)]
    folder = tmp_path_factory.mktemp("fuzz")
    examples = EXAMPLES_PER_TEST if verb == "posture" else max(1, EXAMPLES_PER_TEST // 3)  # encoding: ~1 s each

    @settings(FUZZ, max_examples=examples)
    @given(mutations(azure_recording, where))
    def check(case):
        text, _ = case
        f = folder / "demo.json"
        f.write_text(text)
        extra = ["-o", folder / "tm.json"] if verb == "encode" else []
        contract([verb, f, *extra], f)

    check()


@st.composite
def csv_mutations(draw, lines: list[bytes]) -> bytes:
    """A Kinect v2 CSV with one field, line or byte changed."""
    out = list(lines)
    i = draw(st.integers(0, len(out) - 1))
    kind = draw(st.sampled_from(["field", "field", "drop line", "bytes"]))
    if kind == "drop line":
        del out[i]
    elif kind == "bytes":
        out[i] = out[i][: draw(st.integers(0, len(out[i])))] + draw(st.binary(min_size=1, max_size=4))
    else:
        parts = out[i].split(b",")
        k = draw(st.integers(0, len(parts) - 1))
        token = draw(st.one_of(st.sampled_from([b"nan", b"inf", b"1_0", b"", b"\xff", b"1" * 5000, b"-0", b"3",
                                                b"1e999", b"\xc3\x28", b"5,5"]),
                               st.binary(max_size=3)))
        parts[k] = token
        out[i] = b",".join(parts)
    return b"\n".join(out) + b"\n"


def test_kinect_v2_contract(tmp_path_factory):
    lines = shared_data("kinect-v2-gestures/Ges01_wavehand.csv").read_bytes().splitlines()[:60]
    folder = tmp_path_factory.mktemp("fuzz")

    @FUZZ
    @given(csv_mutations(lines))
    def check(data):
        f = folder / "clip.csv"
        f.write_bytes(data)
        contract(["posture", "--format", "kinect_v2", f], f)

    check()
