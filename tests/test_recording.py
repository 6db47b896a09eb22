"""Recording-format plugins: Azure Kinect JSON and Kinect v2 CSV into the demonstration model,
with short gaps repaired and everything else refused naming file, frame and joint."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from lfo_bt.encoder.recording import MAX_GAP_S, read_recording, recording_formats
from lfo_bt.synth import synthesize
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS
from lfo_bt.scene import load_environment

from conftest import shared_data


@pytest.fixture
def kinect_v2_clip() -> Path:
    """A real Kinect v2 clip (skips, or fails under --require-data / CI, when missing)."""
    return shared_data("kinect-v2-gestures/Ges01_wavehand.csv")


@pytest.fixture(scope="module")
def kitchen():
    return load_environment("kitchen")


@pytest.fixture(scope="module")
def clean(kitchen):
    return synthesize("open-drawer", kitchen, seed=5, noise="none")


def write(tmp_path: Path, rec: dict, name: str = "demo.json") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(rec))
    return p


def test_both_formats_are_registered():
    assert {"azure_kinect", "kinect_v2"} <= set(recording_formats())


def test_azure_kinect_lands_in_world_metres(tmp_path, clean, kitchen):
    demo = read_recording(write(tmp_path, clean.recording), kitchen)
    assert demo.sensor.format == "azure_kinect" and demo.sensor.native_units == "mm"
    assert demo.sensor.camera_pose_source == "recording"
    assert demo.instruction.text == "Open the drawer." and demo.scene == "kitchen"
    assert len(demo.frames) == clean.truth["frames"]
    assert demo.sensor.rate_hz == pytest.approx(30.0, rel=0.01)
    got = demo.joint_array(AZURE_KINECT_JOINTS)
    # camera mm → world m: back where the synthesizer put the joints, to rounding
    assert np.max(np.abs(got - clean.clean_joints)) < 1e-4
    assert demo.track("drawer") is not None
    assert np.allclose(demo.times()[0], 0.0) and np.all(np.diff(demo.times()) > 0)


def test_kinect_v2_csv_reads_real_clip(kinect_v2_clip):
    KINECT_V2 = kinect_v2_clip
    demo = read_recording(KINECT_V2)
    assert demo.sensor.format == "kinect_v2" and len(demo.frames) == 154
    assert demo.sensor.camera_pose_source == "identity"
    # own left shoulder is at negative camera x (the sensor's right) for a person facing it
    assert demo.positions("SHOULDER_LEFT")[0][0] < demo.positions("SHOULDER_RIGHT")[0][0]
    assert demo.repairs == []  # a clean real recording is left alone


def test_short_dropout_and_missing_body_are_interpolated(tmp_path, clean, kitchen):
    rec = copy.deepcopy(clean.recording)
    j = AZURE_KINECT_JOINTS.index("WRIST_RIGHT")
    for i in (40, 41, 42):
        rec["frames"][i]["bodies"][0]["joint_confidence"][j] = 0
        rec["frames"][i]["bodies"][0]["joint_positions"][j] = [0.0, 0.0, 0.0]
    for i in (60, 61):
        rec["frames"][i]["bodies"] = []
        rec["frames"][i]["num_bodies"] = 0
    demo = read_recording(write(tmp_path, rec), kitchen)
    w = demo.positions("WRIST_RIGHT")
    truth = clean.clean_joints[:, j]
    assert np.max(np.linalg.norm(w[40:43] - truth[40:43], axis=1)) < 0.01
    assert np.max(np.linalg.norm(demo.positions("PELVIS")[60:62] - clean.clean_joints[60:62, 0], axis=1)) < 0.01
    assert any("WRIST_RIGHT" in r and "interpolated" in r for r in demo.repairs)
    assert demo.frames[41].confidence["WRIST_RIGHT"] == 0.0


def test_swapped_wrists_are_caught_and_repaired(tmp_path, clean, kitchen):
    rec = copy.deepcopy(clean.recording)
    a, b = AZURE_KINECT_JOINTS.index("WRIST_LEFT"), AZURE_KINECT_JOINTS.index("WRIST_RIGHT")
    for i in range(70, 74):
        jp = rec["frames"][i]["bodies"][0]["joint_positions"]
        jp[a], jp[b] = jp[b], jp[a]
    demo = read_recording(write(tmp_path, rec), kitchen)
    err = np.linalg.norm(demo.positions("WRIST_RIGHT")[70:74] - clean.clean_joints[70:74, b], axis=1)
    assert np.max(err) < 0.02
    assert any("jumped" in r for r in demo.repairs)


def test_long_dropout_is_refused_naming_frame_and_joint(tmp_path, clean, kitchen):
    rec = copy.deepcopy(clean.recording)
    j = AZURE_KINECT_JOINTS.index("ELBOW_LEFT")
    n = int(MAX_GAP_S * 30) + 4
    for i in range(50, 50 + n):
        rec["frames"][i]["bodies"][0]["joint_confidence"][j] = 0
    with pytest.raises(BadInput) as e:
        read_recording(write(tmp_path, rec), kitchen)
    msg = str(e.value)
    assert "demo.json: frames[50]" in msg and "ELBOW_LEFT" in msg


def test_long_body_loss_is_refused(tmp_path, clean, kitchen):
    rec = copy.deepcopy(clean.recording)
    for i in range(30, 45):
        rec["frames"][i]["bodies"] = []
    with pytest.raises(BadInput, match=r"frames\[30\].*no body tracked"):
        read_recording(write(tmp_path, rec), kitchen)


def test_empty_recording_is_refused(tmp_path, clean):
    rec = copy.deepcopy(clean.recording)
    rec["frames"] = []
    with pytest.raises(BadInput, match="empty recording"):
        read_recording(write(tmp_path, rec))
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(BadInput):
        read_recording(empty, fmt="kinect_v2")


def test_timestamps_out_of_order_are_refused(tmp_path, clean):
    rec = copy.deepcopy(clean.recording)
    rec["frames"][20]["timestamp_usec"] = rec["frames"][18]["timestamp_usec"]
    with pytest.raises(BadInput, match=r"frames\[20\].*out of order"):
        read_recording(write(tmp_path, rec))


def test_a_joint_set_that_is_not_a_body_is_refused(tmp_path, clean):
    rec = copy.deepcopy(clean.recording)
    rec["joint_names"] = ["CUP", "SAUCER", "SPOON"]
    for f in rec["frames"]:
        for b in f["bodies"]:
            b["joint_positions"] = b["joint_positions"][:3]
            b["joint_confidence"] = b["joint_confidence"][:3]
    with pytest.raises(BadInput, match="not a body"):
        read_recording(write(tmp_path, rec))
    rec2 = copy.deepcopy(clean.recording)
    rec2["frames"][7]["bodies"][0]["joint_positions"] = rec2["frames"][7]["bodies"][0]["joint_positions"][:20]
    with pytest.raises(BadInput, match=r"frames\[7\]\.bodies\[0\]\.joint_positions.*not a body"):
        read_recording(write(tmp_path, rec2))


def test_kinect_v2_nan_and_untracked_joints(tmp_path, kinect_v2_clip):
    KINECT_V2 = kinect_v2_clip
    lines = KINECT_V2.read_text().splitlines()
    parts = lines[10].split(",")
    parts[1 + 4 * 10: 1 + 4 * 10 + 3] = ["nan", "nan", "nan"]  # WristRight of frame 10
    lines[10] = ",".join(parts)
    p = tmp_path / "clip.csv"
    p.write_text("\n".join(lines) + "\n")
    demo = read_recording(p)
    ref = read_recording(KINECT_V2)
    assert np.linalg.norm(demo.positions("WRIST_RIGHT")[10] - ref.positions("WRIST_RIGHT")[10]) < 0.03
    # and a clip where the right wrist is never tracked is refused
    bad = []
    for line in KINECT_V2.read_text().splitlines():
        q = line.split(",")
        q[1 + 4 * 10 + 3] = "0"
        bad.append(",".join(q))
    p.write_text("\n".join(bad))
    with pytest.raises(BadInput, match=r"clip.csv: line 1: joint WRIST_RIGHT missing"):
        read_recording(p)
