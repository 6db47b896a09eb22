"""`lfo-bt posture` against Microsoft's own Labanotation of three real Kinect v2 clips.

Microsoft's LabanEditor (kinect.py) numbers frames 33 ms apart and inserts
``int(gap / 30) - 1`` interpolated frames wherever two captured frames are more than
40 ms apart; we replay that to pair each captured frame with its Labanotation sample.
Their "elbow" is our upper arm (shoulder → elbow), their "wrist" our forearm.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lfo_bt.cli import main
from lfo_bt.encoder.posture import SEGMENTS, digitize_sectors, segment_directions
from lfo_bt.encoder.recording import read_recording

from conftest import SHARED_DATA, shared_data

DATA = SHARED_DATA / "kinect-v2-gestures"
CLIPS = ["Ges01_wavehand", "Ges02_balancinghands", "Ges03_drawlines"]
KEYS = {"right_upper_arm": "right elbow", "right_forearm": "right wrist",
        "left_upper_arm": "left elbow", "left_forearm": "left wrist"}
LEVEL = {"High": "high", "Normal": "middle", "Low": "low"}

#: The agreement docs/encoder.md and the README quote, per clip, in percent (one decimal):
#: largest-dot digitizer, Microsoft's sector boundaries, names mirrored.  The test below
#: recomputes them, so a change of the digitizer that moves a figure fails here until the
#: docs say the new figure.
QUOTED = {
    "Ges01_wavehand": (99.0, 100.0, 51.6),
    "Ges02_balancinghands": (98.0, 100.0, 54.7),
    "Ges03_drawlines": (99.6, 100.0, 37.8),
}


@pytest.fixture
def _real_clips():
    """Every test here reads the real clips: skip (or fail under --require-data / CI) without them."""
    for clip in CLIPS:
        for suffix in (".csv", ".laban-naive.json"):
            shared_data(f"kinect-v2-gestures/{clip}{suffix}")


def ms_code(pair: list[str], mirror: bool = False) -> str:
    direction, level = pair
    if direction == "Place":
        return f"place-{LEVEL[level]}"
    d = direction.lower().replace(" ", "-")
    if mirror:
        d = d.replace("left", "#").replace("right", "left").replace("#", "right")
    return f"{d}-{LEVEL[level]}"


def ms_ordinals(csv: Path) -> list[int]:
    ticks = [int(line.split(",")[0]) for line in csv.read_text().splitlines() if line.strip()]
    out, k = [], 0
    for i, c in enumerate(ticks):
        if i and (c - ticks[i - 1]) // 10000 > 40:
            k += int(((c - ticks[i - 1]) // 10000) / 30) - 1
        out.append(k)
        k += 1
    return out


def reference(clip: str) -> list[dict]:
    data = json.loads((DATA / f"{clip}.laban-naive.json").read_text())
    return list(next(iter(data.values())).values())


def agreement(codes: list[dict], clip: str, mirror: bool = False) -> float:
    ref = reference(clip)
    ords = ms_ordinals(DATA / f"{clip}.csv")
    assert len(ords) == len(codes) and ords[-1] == len(ref) - 1
    hits = total = 0
    for frame, o in zip(codes, ords):
        for seg, key in KEYS.items():
            hits += frame[seg] == ms_code(ref[o][key], mirror)
            total += 1
    return hits / total


@pytest.mark.usefixtures("_real_clips")
@pytest.mark.parametrize("clip", CLIPS)
def test_posture_cli_agrees_with_microsoft_labanotation(clip, capsys):
    assert main(["posture", "--json", str(DATA / f"{clip}.csv")]) == 0
    frames = json.loads(capsys.readouterr().out)["frames"]
    ours = agreement(frames, clip)
    mirrored = agreement(frames, clip, mirror=True)
    # Microsoft's own level boundaries (22.5°/67.5°/…) on the same segment vectors
    demo = read_recording(DATA / f"{clip}.csv")
    dirs = segment_directions(demo)
    sector = [{s.value: digitize_sectors(dirs[i, k]).value for k, s in enumerate(SEGMENTS)} for i in range(len(dirs))]
    theirs = agreement(sector, clip)
    print(f"\n{clip}: agreement largest-dot {ours:.1%}, Microsoft sectors {theirs:.1%}, "
          f"left/right mirrored {mirrored:.1%} ({len(frames)} frames × 4 segments)")
    # the figures the docs quote, to their rounding
    assert (round(ours * 100, 1), round(theirs * 100, 1), round(mirrored * 100, 1)) == QUOTED[clip]
    assert ours >= 0.90
    assert theirs >= 0.90
    # the left/right convention is the right one: mirroring the names must be much worse
    assert mirrored < ours - 0.3


@pytest.mark.usefixtures("_real_clips")
def test_posture_cli_text_output(capsys):
    assert main(["posture", str(DATA / "Ges01_wavehand.csv")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:3] == ["t", "[s]", "right_upper_arm"]
    assert len(lines) == 1 + 154
    # the right hand waves: the right upper arm is raised at some point, the left never is
    body = [line.split() for line in lines[1:]]
    assert any(r[1].endswith("-high") or r[1] == "place-high" for r in body)
    assert not any(r[3].endswith("-high") or r[3] == "place-high" for r in body)


def test_posture_cli_refuses_missing_file(tmp_path, capsys):
    assert main(["posture", str(tmp_path / "nope.json")]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.usefixtures("_real_clips")
def test_body_frame_is_right_handed_and_left_is_own_left():
    demo = read_recording(DATA / "Ges01_wavehand.csv")
    from lfo_bt.encoder.posture import body_axes

    R = body_axes(demo)[0]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0
    left = R.T @ (demo.positions("SHOULDER_LEFT")[0] - demo.positions("SHOULDER_RIGHT")[0])
    assert left[1] > 0.3  # own left shoulder is on +y
