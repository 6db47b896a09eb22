"""Hard inputs, as a new user (or a fuzzer) gives them: every case answers exit 2 with a
message naming the file and the place in it — never a traceback, never a silent exit 0.

Cases are the issue's lists "Fuzzed inputs", "Wrong exits" and "Silent nonsense" (issue 15);
the property-based versions are in ``test_fuzz_contract.py``.
"""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import EXAMPLES, MINIMAL
from lfo_bt.cli import main
from lfo_bt.scene import load_environment

DEEP = 100_000
HUGE = "1" * 5000


def cli(capsys, *argv) -> tuple[int, str, str]:
    """Run the CLI in-process; an exception escaping ``main`` is a traceback (the test fails)."""
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def lfo(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lfo_bt", *args], capture_output=True, timeout=120, **kw)


@pytest.fixture(scope="module")
def recording() -> dict:
    from lfo_bt.synth import synthesize

    return synthesize("pick-carry-place-cup", load_environment("kitchen"), seed=3, noise="none").recording


def write(tmp_path: Path, data, name: str = "demo.json") -> Path:
    p = tmp_path / name
    if isinstance(data, bytes):
        p.write_bytes(data)
    else:
        p.write_text(data if isinstance(data, str) else json.dumps(data))
    return p


def refused(code: int, err: str, *needles: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)


# --- recordings: wrong JSON types in an Azure Kinect file ------------------------------------

def _set(rec: dict, path: str, value) -> dict:
    rec = copy.deepcopy(rec)
    node = rec
    keys = path.split("/")
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return rec


AZURE_WRONG_TYPES = [
    ("lfo_bt/object_tracks", 5, "lfo_bt.object_tracks"),
    ("frames/4/bodies", 5, "frames[4].bodies"),
    ("frames/4/bodies/0/body_id", [1], "frames[4].bodies[0].body_id"),
    ("frames/4/bodies/0/body_id", {}, "frames[4].bodies[0].body_id"),
    ("frames/4/bodies/0/joint_confidence", "x", "frames[4].bodies[0].joint_confidence"),
    ("frames/4/bodies/0/joint_confidence", {}, "frames[4].bodies[0].joint_confidence"),
    ("frames/4/bodies/0/joint_positions/3", ["1", "2", "3"], "frames[4].bodies[0].joint_positions"),
    ("frames/4/bodies/0/joint_positions/3", [True, 0, 0], "frames[4].bodies[0].joint_positions"),
    ("lfo_bt/T_world_camera", "abc", "lfo_bt.T_world_camera"),
    ("lfo_bt/T_world_camera", {}, "lfo_bt.T_world_camera"),
    ("lfo_bt/T_world_camera", [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "lfo_bt.T_world_camera"),
    ("lfo_bt/scene", 5, "lfo_bt.scene"),
    ("lfo_bt/scene", ["kitchen"], "lfo_bt.scene"),
    ("frames/2/timestamp_usec", "12", "frames[2].timestamp_usec"),
    ("lfo_bt/object_tracks/0/positions", "far", "lfo_bt.object_tracks[0]"),
]


@pytest.mark.parametrize("verb", ["posture", "encode"])
@pytest.mark.parametrize("where,value,path", AZURE_WRONG_TYPES, ids=[f"{w}={v!r}"[:60] for w, v, _ in AZURE_WRONG_TYPES])
def test_azure_kinect_wrong_types_are_refused_naming_file_and_path(tmp_path, capsys, recording, verb, where, value, path):
    f = write(tmp_path, _set(recording, where, value))
    extra = ["-o", tmp_path / "tm.json"] if verb == "encode" else []
    code, _, err = cli(capsys, verb, f, *extra)
    refused(code, err, f"{f}: {path}")
    assert not (tmp_path / "tm.json").exists()


def test_5000_digit_timestamp_is_refused(tmp_path, capsys, recording):
    text = json.dumps(recording).replace(f'"timestamp_usec": {recording["frames"][3]["timestamp_usec"]}',
                                         f'"timestamp_usec": {HUGE}', 1)
    f = write(tmp_path, text)
    code, _, err = cli(capsys, "posture", f)
    refused(code, err, f"{f}: frames[3].timestamp_usec")


@pytest.mark.parametrize("verb", ["posture", "encode", "validate", "show"])
@pytest.mark.parametrize("shape", ["array", "object"])
def test_nesting_100000_deep_is_refused(tmp_path, capsys, verb, shape):
    inner = "[" * DEEP + "]" * DEEP if shape == "array" else '{"a":' * DEEP + "1" + "}" * DEEP
    f = write(tmp_path, '{"frames": [], "bodies": ' + inner + "}")
    extra = ["-o", tmp_path / "tm.json"] if verb == "encode" else []
    code, _, err = cli(capsys, verb, f, *extra)
    refused(code, err, str(f), "nested deeper than")


@pytest.mark.parametrize("verb", ["validate", "show"])
def test_5000_digit_integer_in_a_task_model(write_json, capsys, minimal_doc, verb):
    text = json.dumps(minimal_doc).replace('"force": 2.0', f'"force": {HUGE}', 1)
    f = write_json(text)
    code, _, err = cli(capsys, verb, f)
    refused(code, err, f"{f}: operations[0].tasks[1].skill.force")


def test_kinect_v2_csv_with_a_non_utf8_byte(tmp_path, capsys):
    from conftest import shared_data

    lines = shared_data("kinect-v2-gestures/Ges01_wavehand.csv").read_bytes().splitlines(keepends=True)
    lines[6] = lines[6].replace(b",", b"\xff,", 1)
    f = write(tmp_path, b"".join(lines), "clip.csv")
    for verb in ("posture", "encode"):
        extra = ["-o", tmp_path / "tm.json", "--scene", "kitchen"] if verb == "encode" else []
        code, _, err = cli(capsys, verb, f, *extra)
        refused(code, err, f"{f}: line 7", "UTF-8")


@pytest.mark.parametrize("sidecar", ["latin1", "directory"])
def test_kinect_v2_instruction_sidecar_not_text(tmp_path, capsys, sidecar):
    from conftest import shared_data

    f = write(tmp_path, shared_data("kinect-v2-gestures/Ges01_wavehand.csv").read_bytes(), "clip.csv")
    side = tmp_path / "clip.instruction.txt"
    if sidecar == "latin1":
        side.write_bytes("Öffne die Tür.".encode("latin-1"))
    else:
        side.mkdir()
    code, _, err = cli(capsys, "posture", f)
    refused(code, err, str(side))


def test_encode_output_naming_a_directory(tmp_path, capsys, recording):
    f = write(tmp_path, recording)
    out = tmp_path / "models"
    out.mkdir()
    code, _, err = cli(capsys, "encode", f, "-o", out)
    refused(code, err, f"{out}: ", "directory")
    assert list(out.iterdir()) == []


def test_other_outputs_naming_a_directory(tmp_path, capsys):
    d = tmp_path / "d"
    d.mkdir()
    code, _, err = cli(capsys, "synth", "open-drawer", "-o", d)
    refused(code, err, str(d), "directory")
    code, _, err = cli(capsys, "run", EXAMPLES / "open-drawer.json", "--report", d)
    refused(code, err, str(d), "directory")


@pytest.mark.parametrize("env_change", ["no areas", "not utf-8"])
def test_environment_json_that_cannot_be_a_scene(tmp_path, capsys, recording, env_change):
    env = load_environment("kitchen").model_dump(mode="json")
    if env_change == "no areas":
        env["areas"] = []
        envf = write(tmp_path, env, "env.json")
        needle = f"{envf}: areas"
    else:
        envf = write(tmp_path, json.dumps(env).encode() + b"\xfe", "env.json")
        needle = f"{envf}: "
    f = write(tmp_path, recording)
    code, _, err = cli(capsys, "encode", f, "-o", tmp_path / "tm.json", "--scene", envf)
    refused(code, err, needle)


# --- task models: show prints any string safely ---------------------------------------------

@pytest.mark.parametrize("text", ["[/]", "[/bold]", "[bold]x", "a\\[b]"])
def test_show_prints_rich_markup_literally(tmp_path, minimal_doc, text):
    minimal_doc["instruction"] = f"Pick {text} up."
    minimal_doc["operations"][0]["name"] = text
    minimal_doc["operations"][0]["tasks"][0]["skill"]["attributes"] = {"color": text}
    d = tmp_path / text.replace("/", "_")
    d.mkdir()
    f = d / f"m{text.replace('/', '_')}.json"
    f.write_text(json.dumps(minimal_doc))
    r = lfo("show", str(f))
    out, err = r.stdout.decode(), r.stderr.decode()
    assert r.returncode == 0, err
    assert f"Pick {text} up." in out and str(f) in out and f"color={text}" in out


def test_show_and_validate_print_lone_surrogates(tmp_path, minimal_doc):
    minimal_doc["instruction"] = "cup \ud800 here"
    minimal_doc["operations"][0]["name"] = "\udfff"
    f = tmp_path / "s.json"
    f.write_text(json.dumps(minimal_doc))  # JSON escapes: "\ud800"
    for verb in ("show", "validate"):
        r = lfo(verb, str(f))
        assert r.returncode == 0, r.stderr.decode()
        assert b"Traceback" not in r.stderr
    assert b"cup \\ud800 here" in lfo("show", str(f)).stdout


def test_a_path_with_a_lone_surrogate_is_printed(tmp_path, minimal_doc):
    f = tmp_path / os.fsdecode(b"m\xff.json")  # not UTF-8: Python sees "\udcff" in the path
    f.write_text(json.dumps(minimal_doc))
    for verb in ("validate", "show"):
        r = subprocess.run([sys.executable, "-m", "lfo_bt", verb, str(f)], capture_output=True, timeout=120)
        assert r.returncode == 0 and b"Traceback" not in r.stderr, r.stderr


# --- wrong exits ---------------------------------------------------------------------------

@pytest.mark.parametrize("width", ["-3", "0"])
def test_posture_smooth_must_be_positive(tmp_path, capsys, recording, width):
    f = write(tmp_path, recording)
    with pytest.raises(SystemExit) as e:
        main(["posture", str(f), "--smooth", width])
    assert e.value.code == 2
    assert "--smooth" in capsys.readouterr().err


def _doc_with(minimal_doc: dict, task: int, field: str, value) -> dict:
    minimal_doc["operations"][0]["tasks"][task]["skill"][field] = value
    return minimal_doc


PHYSICAL = [
    ("PC-NC force 1e6 N", 1, "force", 1e6, "operations[0].tasks[1].skill.force"),
    ("NC-PC force 1e6 N", 3, "force", 1e6, "operations[0].tasks[3].skill.force"),
    ("force 1e308 N", 1, "force", 1e308, "operations[0].tasks[1].skill.force"),
    ("waypoint 100 m away", 2, "waypoints", [[0.27, 0.02, 0.93], [100.0, 0.0, 0.93]], "operations[0].tasks[2].skill.waypoints[1][0]"),
    ("200,000 waypoints", 2, "waypoints", [[0.27, 0.02, 0.93]] * 200_000, "operations[0].tasks[2].skill.waypoints"),
]


@pytest.mark.parametrize("case,task,field,value,path", PHYSICAL, ids=[c[0] for c in PHYSICAL])
def test_physical_fields_have_physical_bounds(write_json, capsys, minimal_doc, case, task, field, value, path):
    f = write_json(_doc_with(minimal_doc, task, field, value))
    code, out, err = cli(capsys, "validate", f)
    refused(code, err, f"{f}: {path}")
    assert "ok " not in out


def test_run_with_a_force_the_robot_cannot_exert_exits_2(write_json, capsys, minimal_doc):
    _doc_with(minimal_doc, 1, "force", 1e6)
    _doc_with(minimal_doc, 3, "force", 1e6)
    f = write_json(minimal_doc)
    code, _, err = cli(capsys, "run", f, "--display", "quiet")
    refused(code, err, f"{f}: operations[0].tasks[1].skill.force", f"{f}: operations[0].tasks[3].skill.force")


def test_force_flag_and_model_share_one_cap(write_json, capsys, minimal_doc):
    from lfo_bt.model.skills import MAX_HAND_FORCE_N

    _doc_with(minimal_doc, 1, "force", MAX_HAND_FORCE_N)
    assert cli(capsys, "validate", write_json(minimal_doc))[0] == 0
    _doc_with(minimal_doc, 1, "force", MAX_HAND_FORCE_N * 1.01)
    assert cli(capsys, "validate", write_json(minimal_doc))[0] == 2
    code, _, err = cli(capsys, "run", EXAMPLES / "open-drawer.json", "--force", str(MAX_HAND_FORCE_N * 1.01))
    refused(code, err, "--force", f"0..{MAX_HAND_FORCE_N:g} N")


@pytest.mark.parametrize("value", [1e308, -1.0, 1e5])
def test_t_end_within_a_demonstration(write_json, capsys, minimal_doc, value):
    minimal_doc["operations"][0]["tasks"][1]["t_start"] = 0.0
    minimal_doc["operations"][0]["tasks"][1]["t_end"] = value
    f = write_json(minimal_doc)
    refused(*cli(capsys, "validate", f)[::2], f"{f}: operations[0].tasks[1].t_end")


# --- silent nonsense -----------------------------------------------------------------------

@pytest.mark.parametrize("field,value,path", [
    ("force", "5", "operations[0].tasks[1].skill.force"),
    ("force", True, "operations[0].tasks[1].skill.force"),
    ("axis", ["0", "0", "-1"], "operations[0].tasks[1].skill.axis[0]"),
    ("axis", [False, False, True], "operations[0].tasks[1].skill.axis[0]"),
])
def test_numbers_are_strict(write_json, capsys, minimal_doc, field, value, path):
    f = write_json(_doc_with(minimal_doc, 1, field, value))
    code, _, err = cli(capsys, "validate", f)
    refused(code, err, f"{f}: {path}", "number")


def test_t_start_after_t_end_is_refused(write_json, capsys, minimal_doc):
    minimal_doc["operations"][0]["tasks"][2]["t_start"] = 3.0
    minimal_doc["operations"][0]["tasks"][2]["t_end"] = 2.0
    f = write_json(minimal_doc)
    refused(*cli(capsys, "validate", f)[::2], f"{f}: operations[0].tasks[2]", "t_start")


def test_an_angle_of_1000_rad_is_refused(write_json, capsys):
    doc = json.loads((EXAMPLES / "open-fridge.json").read_text())
    j = next(j for j, t in enumerate(doc["operations"][0]["tasks"]) if t["type"] == "RV-RV")
    doc["operations"][0]["tasks"][j]["skill"]["angle"] = 1000.0
    f = write_json(doc)
    refused(*cli(capsys, "validate", f)[::2], f"{f}: operations[0].tasks[{j}].skill.angle")


def test_camera_transform_in_millimetres_is_refused(tmp_path, capsys, recording):
    rec = copy.deepcopy(recording)
    T = rec["lfo_bt"]["T_world_camera"]
    for row in T[:3]:
        row[3] *= 1000.0  # the translation in mm
    f = write(tmp_path, rec)
    code, _, err = cli(capsys, "encode", f, "-o", tmp_path / "tm.json")
    refused(code, err, f"{f}: lfo_bt.T_world_camera", "millimetres")
    assert not (tmp_path / "tm.json").exists()


def test_positions_that_cannot_belong_to_the_scene_are_refused(tmp_path, capsys, recording):
    """A camera 5 m off (metres, but of another rig): the person cannot stand in the scene."""
    rec = copy.deepcopy(recording)
    rec["lfo_bt"]["T_world_camera"][0][3] += 5.0
    f = write(tmp_path, rec)
    code, _, err = cli(capsys, "encode", f, "-o", tmp_path / "tm.json")
    refused(code, err, f"{f}: lfo_bt.T_world_camera", "scene 'kitchen'")
    assert not (tmp_path / "tm.json").exists()


def test_unknown_scene_inside_a_recording_names_file_and_path(tmp_path, capsys, recording):
    f = write(tmp_path, _set(recording, "lfo_bt/scene", "garage"))
    code, _, err = cli(capsys, "encode", f, "-o", tmp_path / "tm.json")
    refused(code, err, f"{f}: lfo_bt.scene: unknown scene 'garage'", "kitchen")


def test_posture_json_into_a_closed_pipe(tmp_path):
    from lfo_bt.synth import synthesize

    # 40 s: more JSON than a pipe buffers, so the writer is still writing when the reader goes
    long = synthesize("open-drawer", load_environment("kitchen"), seed=1, noise="none", duration_s=40.0).recording
    f = write(tmp_path, long)
    p = subprocess.Popen([sys.executable, "-m", "lfo_bt", "posture", str(f), "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    head = p.stdout.read(100)  # `| head -c 100`
    p.stdout.close()
    err = p.stderr.read().decode()
    code = p.wait(timeout=120)
    assert head.startswith(b'{"frames"')
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    assert code == 141  # as a shell tool stopped by SIGPIPE: quiet, not a crash


def test_a_waypoint_outside_the_scene_is_refused_by_validate_and_run(write_json, capsys, minimal_doc):
    """5 m in front of the robot is inside a room (the schema's bound) but not in the kitchen."""
    from lfo_bt.decoder.execute import preflight
    from lfo_bt.errors import BadInput
    from lfo_bt.model.taskmodel import validate_document

    minimal_doc["operations"][0]["tasks"][2]["skill"]["waypoints"][1] = [5.0, 0.0, 0.93]
    f = write_json(minimal_doc)
    code, out, err = cli(capsys, "validate", f)
    refused(code, err, f"{f}: operations[0].tasks[2].skill.waypoints[1]", "outside scene 'kitchen'")
    with pytest.raises(BadInput, match=r"operations\[0\]\.tasks\[2\]\.skill\.waypoints\[1\]: .*outside scene"):
        preflight(validate_document(minimal_doc), load_environment("kitchen"), "t.json")


def test_atomic_write_gives_the_mode_a_plain_open_would(tmp_path):
    """mkstemp's 0600 must not leak into reports and task models others read."""
    import os
    import stat

    from lfo_bt.fileio import atomic_write

    old = os.umask(0o022)
    try:
        atomic_write(tmp_path / "report.json", "{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "report.json").stat().st_mode) == 0o644
