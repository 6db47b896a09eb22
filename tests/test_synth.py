"""The synthetic demonstrator: human-like, in the kitchen's geometry, deterministic, honest noise."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lfo_bt.cli import main
from lfo_bt.synth import OPERATIONS, RATE_HZ, min_jerk, synthesize
from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS
from lfo_bt.scene import load_environment
from lfo_bt.model.posture import is_possible


@pytest.fixture(scope="module")
def kitchen():
    return load_environment("kitchen")


def hand(syn) -> np.ndarray:
    return syn.clean_joints[:, AZURE_KINECT_JOINTS.index(f"HAND_{syn.truth['hand'].upper()}")]


def test_min_jerk_profile():
    s = min_jerk(np.linspace(0, 1, 101))
    v = np.gradient(s)
    assert s[0] == 0 and s[-1] == pytest.approx(1) and np.all(np.diff(s) >= 0)
    assert np.argmax(v) == 50 and v[0] < 1e-3 and v[-1] < 1e-3  # bell-shaped, symmetric


def test_deterministic_in_seed(kitchen):
    a = synthesize("open-fridge", kitchen, seed=11, noise="nominal")
    b = synthesize("open-fridge", kitchen, seed=11, noise="nominal")
    c = synthesize("open-fridge", kitchen, seed=12, noise="nominal")
    assert json.dumps(a.recording) == json.dumps(b.recording)
    assert json.dumps(a.recording) != json.dumps(c.recording)


@pytest.mark.parametrize("op", list(OPERATIONS))
def test_operation_is_human_like_and_in_the_scene(kitchen, op):
    syn = synthesize(op, kitchen, seed=2, noise="none")
    t = syn.truth
    h = hand(syn)
    assert t["reach_error_m"] < 0.01  # the arm reaches every target the plan asks for
    speed = np.linalg.norm(np.diff(h, axis=0), axis=1) * RATE_HZ
    g0, g1 = t["grasp_pause_frames"]
    r0, r1 = t["release_pause_frames"]
    assert speed[g0 + 1:g1 - 1].max() < 1e-3 and speed[r0 + 1:r1 - 1].max() < 1e-3  # pauses
    assert 0.3 < speed[:g0].max() < 2.5  # a reach at human speed [m/s]
    # single-peaked (bell-shaped) reach speed
    reach = speed[:g0]
    peak = int(np.argmax(reach))
    assert np.all(np.diff(reach[peak:]) <= 1e-6) or np.sum(np.diff(reach[peak:]) > 1e-4) <= 1
    # the hand is at the scene's target when it grasps: the object track starts there
    obj = np.array(syn.recording["lfo_bt"]["object_tracks"][0]["positions"][0])  # mm, camera
    T = np.array(syn.recording["lfo_bt"]["T_world_camera"])
    obj_w = T[:3, :3] @ (obj / 1000.0) + T[:3, 3]
    assert np.linalg.norm(obj_w - h[t["grasp_frame"]]) < 0.06
    assert t["grasp_location"] in {a.name for a in kitchen.areas}
    # a natural arm: every clean frame is in the table of possible postures
    for f in t["postures"]:
        assert is_possible("right", f["right_upper_arm"], f["right_forearm"])
        assert is_possible("left", f["left_upper_arm"], f["left_forearm"])


def test_articulation_paths_follow_the_scene(kitchen):
    syn = synthesize("open-fridge", kitchen, seed=4, noise="none")
    door = kitchen.articulation("fridge-door")
    h = hand(syn)
    g, r = syn.truth["grasp_frame"], syn.truth["release_frame"]
    radial = np.linalg.norm((h[g:r] - np.array(door.anchor))[:, :2], axis=1)
    assert np.ptp(radial) < 0.002  # on the door's circle about the real hinge
    syn = synthesize("open-drawer", kitchen, seed=4, noise="none")
    h = hand(syn)
    g, r = syn.truth["grasp_frame"], syn.truth["release_frame"]
    d = h[r] - h[g]
    assert np.degrees(np.arccos(d @ np.array(kitchen.articulation("drawer").axis) / np.linalg.norm(d))) < 1.0


def test_noise_levels(kitchen):
    clean = synthesize("wipe-table", kitchen, seed=3, noise="none")
    nominal = synthesize("wipe-table", kitchen, seed=3, noise="nominal")
    high = synthesize("wipe-table", kitchen, seed=3, noise="high")
    assert clean.truth["tracker_events"] == []
    assert len(high.truth["tracker_events"]) > len(nominal.truth["tracker_events"]) > 0

    def jitter(s) -> float:  # median error of the recorded pelvis against the clean one [m]
        T = np.array(s.recording["lfo_bt"]["T_world_camera"])
        j = AZURE_KINECT_JOINTS.index("PELVIS")
        err = [np.linalg.norm(T[:3, :3] @ (np.array(f["bodies"][0]["joint_positions"][j]) / 1000) + T[:3, 3]
                              - clean.clean_joints[i, j])
               for i, f in enumerate(s.recording["frames"]) if f["bodies"]]
        return float(np.median(err))

    assert jitter(clean) < 1e-4 < 2e-3 < jitter(nominal) < jitter(high)


def test_synth_cli_writes_recording_and_truth(tmp_path, capsys):
    out, truth = tmp_path / "demo.json", tmp_path / "truth.json"
    assert main(["synth", "close-drawer", "--seed", "1", "-o", str(out), "--truth", str(truth), "--noise", "high"]) == 0
    rec, tr = json.loads(out.read_text()), json.loads(truth.read_text())
    assert rec["joint_names"] == list(AZURE_KINECT_JOINTS) and rec["frames"][0]["bodies"]
    assert "sequence" not in json.dumps(rec["lfo_bt"])  # no ground truth leaks into the recording
    assert tr["sequence"] == ["grasp", "PR-PR", "PR-OP", "release"] and tr["noise"] == "high"
    assert "close-drawer" in capsys.readouterr().out
    assert main(["synth", "juggle-cups", "-o", str(out)]) == 2  # an unknown operation: exit 2, naming the known ones
    assert "juggle-cups" in capsys.readouterr().err
