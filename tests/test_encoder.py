"""The encoder on synthesized demonstrations: does it recover what was demonstrated?

A few seeds per operation at nominal tracker noise; the full sweep with figures is
``benchmarks/bench_encoder.py``.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from lfo_bt.cli import main
from lfo_bt.encoder.pipeline import encode_demonstration
from lfo_bt.encoder.recording import read_recording
from lfo_bt.synth import OPERATIONS, synthesize
from lfo_bt.errors import BadInput
from lfo_bt.scene import load_environment
from lfo_bt.model.taskmodel import load_task_model


@pytest.fixture(scope="module")
def kitchen():
    return load_environment("kitchen")


def encode(tmp_path: Path, op: str, seed: int, kitchen, noise: str = "nominal"):
    syn = synthesize(op, kitchen, seed=seed, noise=noise)
    p = tmp_path / f"{op}-{seed}.json"
    p.write_text(json.dumps(syn.recording))
    return syn, encode_demonstration(read_recording(p, kitchen), kitchen)


def angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.degrees(math.acos(float(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))))


@pytest.mark.parametrize("op", list(OPERATIONS))
@pytest.mark.parametrize("seed", [0, 7])
def test_encoder_recovers_sequence_events_and_locations(tmp_path, kitchen, op, seed):
    syn, enc = encode(tmp_path, op, seed, kitchen)
    truth = syn.truth
    tasks = enc.document.operations[0].tasks
    assert [t.type for t in tasks] == truth["sequence"]
    # within 0.2 s of the middle of the true pause (the benchmark reports the median: ≤ 2 frames)
    assert abs(enc.events.grasp_frame - truth["grasp_frame"]) <= 6
    assert abs(enc.events.release_frame - truth["release_frame"]) <= 6
    grasp, release = tasks[0].skill, tasks[-1].skill
    assert grasp.object == truth["object"] and grasp.hand == truth["hand"]
    assert grasp.location == truth["grasp_location"] and release.location == truth["release_location"]
    assert grasp.grasp_type == truth["grasp_type"]
    assert grasp.attributes == ({"color": "red"} if op == "pick-carry-place-cup" else {})
    # areas are the kitchen's real names; every task carries its posture frames and times
    names = {a.name for a in kitchen.areas}
    assert grasp.location in names and release.location in names
    for t in tasks:
        assert t.posture is not None and len(t.posture.frames) >= 1
        assert t.t_start <= t.t_end
    assert [t.t_start for t in tasks] == sorted(t.t_start for t in tasks)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fridge_arc_parameters(tmp_path, kitchen, seed):
    for op in ("open-fridge", "close-fridge"):
        syn, enc = encode(tmp_path, op, seed, kitchen)
        arc = next(t.skill for t in enc.document.operations[0].tasks if t.type == "RV-RV")
        want = syn.truth["skills"]["RV-RV"]
        assert angle_deg(arc.hinge_axis, want["hinge_axis"]) < 5.0
        assert abs(arc.radius - want["radius"]) < 0.04
        assert arc.angle > 0  # hinge_axis is oriented so the demonstrated swing is positive
        assert abs(arc.angle - want["angle"]) < math.radians(15)
        # the force axis points from the hand toward the hinge, orthogonal to it
        assert abs(float(np.dot(arc.axis, arc.hinge_axis))) < 0.05
        # the hinge centre lies on the kitchen's real hinge line
        anchor = np.array(kitchen.articulation("fridge-door").anchor)
        assert np.linalg.norm((np.array(arc.center) - anchor)[:2]) < 0.04


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_drawer_line_parameters(tmp_path, kitchen, seed):
    for op, sign in (("open-drawer", 1.0), ("close-drawer", -1.0)):
        syn, enc = encode(tmp_path, op, seed, kitchen)
        tasks = {t.type: t.skill for t in enc.document.operations[0].tasks}
        line = tasks["PR-PR"]
        pull = np.array(kitchen.articulation("drawer").axis)  # opening direction
        assert angle_deg(line.axis, sign * pull) < 5.0
        assert line.distance > 0.03
        first = tasks["OP-PR"] if op == "open-drawer" else tasks["PR-OP"]
        assert angle_deg(first.axis, sign * pull) < 20.0


def test_pick_carry_place_parameters(tmp_path, kitchen):
    syn, enc = encode(tmp_path, "pick-carry-place-cup", 4, kitchen)
    tasks = {t.type: t.skill for t in enc.document.operations[0].tasks}
    assert angle_deg(tasks["PC-NC"].axis, [0, 0, 1]) < 20  # lift: up
    assert angle_deg(tasks["NC-PC"].axis, [0, 0, -1]) < 20  # place: down
    wp = np.array(tasks["NC-NC"].waypoints)
    assert len(wp) >= 3
    gaps = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    assert np.all(gaps < 0.06)  # spatially discretized, ~5 cm apart
    shelf = kitchen.area("shelf-top")
    assert shelf.contains(wp[-1], margin=0.08)  # the carry ends over the shelf


def test_wipe_plane(tmp_path, kitchen):
    syn, enc = encode(tmp_path, "wipe-table", 2, kitchen)
    plane = next(t.skill for t in enc.document.operations[0].tasks if t.type == "PC-PC")
    assert angle_deg(plane.axis, [0, 0, -1]) < 10  # press down into the table
    uv = np.array(plane.trajectory)
    area = kitchen.area("wipe-area")
    assert 0.05 < np.ptp(uv[:, 0]) <= max(area.size[:2]) + 0.01  # real strokes, inside the area the person was asked to wipe


def test_open_is_disambiguated_by_what_is_opened(tmp_path, kitchen):
    """The scene knows the fridge door turns and the drawer slides: one candidate each."""
    _, enc = encode(tmp_path, "open-fridge", 5, kitchen)
    assert enc.detected.candidates == [["grasp", "OR-RV", "RV-RV", "release"]]
    _, enc = encode(tmp_path, "open-drawer", 5, kitchen)
    assert enc.detected.candidates == [["grasp", "OP-PR", "PR-PR", "release"]]


@pytest.mark.parametrize("op, expected", [("open-fridge", ["OR-RV", "RV-RV"]), ("open-drawer", ["OP-PR", "PR-PR"])])
def test_open_of_an_unknown_target_is_disambiguated_by_the_trajectory(tmp_path, kitchen, op, expected):
    """Without knowing the target's kind, both readings of "open" are scored on the one fit
    scale, and the hand's path picks the right one."""
    from lfo_bt.encoder.grasp import GraspDetector
    from lfo_bt.encoder.segment import EncoderContext
    from lfo_bt.encoder.tasks import TaskDetector
    from lfo_bt.plugins import get_registry

    syn, _ = encode(tmp_path, op, 5, kitchen)
    demo = read_recording(tmp_path / f"{op}-5.json", kitchen)
    events = GraspDetector(kitchen).detect(demo)

    def context(seq, segs):
        return EncoderContext(demo=demo, environment=kitchen, target=events.target, hand=events.hand,
                              grasp_frame=events.grasp_frame, release_frame=events.release_frame,
                              manipulation=(events.grasp_pause[1], events.release_pause[0]), sequence=tuple(seq))

    detected = TaskDetector(get_registry(), environment=None).detect(demo, events, context)
    assert len(detected.candidates) == 2
    assert detected.sequence[1:3] == expected
    assert max(detected.scores) > min(detected.scores) + 1.0  # not a coin toss


def test_encode_cli_writes_a_valid_task_model(tmp_path, capsys):
    demo, out = tmp_path / "demo.json", tmp_path / "tm.json"
    assert main(["synth", "open-fridge", "--seed", "3", "-o", str(demo)]) == 0
    assert main(["encode", str(demo), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "verbs: open" in text and "RV-RV" in text and "radius" in text
    doc = load_task_model(out)
    assert doc.provenance.source == str(demo) and doc.provenance.encoder.startswith("lfo-bt encoder")
    assert doc.scene == "kitchen"
    assert main(["validate", str(out)]) == 0


def _refused(tmp_path, capsys, rec: dict, *extra: str) -> str:
    demo, out = tmp_path / "bad.json", tmp_path / "tm.json"
    demo.write_text(json.dumps(rec))
    assert main(["encode", str(demo), "-o", str(out), *extra]) == 2
    assert not out.exists()  # nothing half-written
    return capsys.readouterr().err


@pytest.fixture(scope="module")
def fridge(kitchen):
    return synthesize("open-fridge", kitchen, seed=1, noise="nominal").recording


def test_unknown_verb_is_refused(tmp_path, capsys, fridge):
    err = _refused(tmp_path, capsys, fridge, "--instruction", "juggle the cup")
    assert "'juggle' is unknown" in err


def test_grasp_that_never_happens_is_refused(tmp_path, capsys, fridge):
    rec = copy.deepcopy(fridge)
    track = rec["lfo_bt"]["object_tracks"][0]
    track["positions"] = [[p[0] + 1200.0, p[1], p[2]] for p in track["positions"]]  # the handle 1.2 m away (still inside the scene)
    err = _refused(tmp_path, capsys, rec)
    assert "the grasp never happens" in err and "fridge-door" in err


def test_empty_and_unordered_recordings_are_refused(tmp_path, capsys, fridge):
    rec = copy.deepcopy(fridge)
    rec["frames"] = []
    assert "empty recording" in _refused(tmp_path, capsys, rec)
    rec = copy.deepcopy(fridge)
    rec["frames"][3]["timestamp_usec"] -= 100_000
    assert "out of order" in _refused(tmp_path, capsys, rec)


def test_not_a_body_is_refused(tmp_path, capsys, fridge):
    rec = copy.deepcopy(fridge)
    rec["joint_names"] = rec["joint_names"][:4]
    for f in rec["frames"]:
        for b in f["bodies"]:
            b["joint_positions"] = b["joint_positions"][:4]
            b["joint_confidence"] = b["joint_confidence"][:4]
    assert "not a body" in _refused(tmp_path, capsys, rec)


def test_instruction_naming_nothing_graspable_without_tracks(tmp_path, kitchen, fridge):
    rec = copy.deepcopy(fridge)
    rec["lfo_bt"]["object_tracks"] = []
    rec["lfo_bt"]["instruction"] = "Open the window."
    p = tmp_path / "w.json"
    p.write_text(json.dumps(rec))
    with pytest.raises(BadInput, match="names nothing the scene knows"):
        encode_demonstration(read_recording(p, kitchen), kitchen)
