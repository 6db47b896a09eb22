"""Recording format: Kinect v2 body-tracking CSV (Microsoft LabanotationSuite's capture).

One frame per line: a timestamp in 100 ns ticks, then 25 joints × (x, y, z, tracking
state), metres, in Kinect v2 camera space: x to the sensor's left as seen from the
sensor, y up, z away from the sensor (right-handed).  Tracking state 0 = not tracked,
1 = inferred, 2 = tracked; they become confidence 0, 0.5 and 1.

Left and right: the SDK names joints by the demonstrator's own side (``ShoulderLeft`` is
the person's left shoulder; facing the sensor it sits at negative x).  We map the names
one-to-one onto the Azure Kinect names and never look at the sign of the camera's x axis:
the body frame (:func:`lfo_bt.model.posture.body_frame`) is built from the labelled
shoulders, so the only convention that matters is the joint labels, fixed here.  The test
``tests/test_posture_cli.py`` checks it against Microsoft's own Labanotation of the clips.

The CSV carries no instruction: a sidecar ``<file>.instruction.txt`` is read when present
(``lfo-bt encode --instruction`` overrides either).  No camera pose either: a sidecar
``<file>.camera.json`` with ``T_world_camera`` is used when present, else the identity.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfo_bt import hookimpl
from lfo_bt.encoder.recording import assemble_demonstration, camera_pose
from lfo_bt.errors import TOP_LEVEL, BadInput
from lfo_bt.fileio import read_text
from lfo_bt.model.demonstration import Demonstration, Instruction
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["KINECT_V2_JOINTS", "KINECT_V2_TO_AZURE", "KinectV2Reader", "lfo_bt_register_recording_formats"]

#: Kinect v2 joint order in the CSV.
KINECT_V2_JOINTS: tuple[str, ...] = (
    "SpineBase", "SpineMid", "Neck", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight", "SpineShoulder", "HandTipLeft", "ThumbLeft",
    "HandTipRight", "ThumbRight",
)
#: Kinect v2 name → reference (Azure Kinect) name; sides are the demonstrator's own in both.
KINECT_V2_TO_AZURE: dict[str, str] = {
    "SpineBase": "PELVIS", "SpineMid": "SPINE_NAVEL", "Neck": "NECK", "Head": "HEAD",
    "ShoulderLeft": "SHOULDER_LEFT", "ElbowLeft": "ELBOW_LEFT", "WristLeft": "WRIST_LEFT", "HandLeft": "HAND_LEFT",
    "ShoulderRight": "SHOULDER_RIGHT", "ElbowRight": "ELBOW_RIGHT", "WristRight": "WRIST_RIGHT",
    "HandRight": "HAND_RIGHT", "HipLeft": "HIP_LEFT", "KneeLeft": "KNEE_LEFT", "AnkleLeft": "ANKLE_LEFT",
    "FootLeft": "FOOT_LEFT", "HipRight": "HIP_RIGHT", "KneeRight": "KNEE_RIGHT", "AnkleRight": "ANKLE_RIGHT",
    "FootRight": "FOOT_RIGHT", "SpineShoulder": "SPINE_CHEST", "HandTipLeft": "HANDTIP_LEFT",
    "ThumbLeft": "THUMB_LEFT", "HandTipRight": "HANDTIP_RIGHT", "ThumbRight": "THUMB_RIGHT",
}
_STATE_CONFIDENCE = {0: 0.0, 1: 0.5, 2: 1.0}
_FIELDS = 1 + 4 * len(KINECT_V2_JOINTS)


def _number(x: str) -> float:
    """One CSV field: a decimal number, or empty/``nan`` for a missing value.  Python's
    ``float`` also reads ``1_000`` and ``infinity``; a capture never writes them."""
    v = x.strip()
    if v.lower() in ("", "nan"):
        return np.nan
    if "_" in v or v.lower().lstrip("+-") in ("inf", "infinity"):
        raise ValueError(f"could not convert string to float: {v[:40]!r}")
    return float(v)


def _fields(line: str) -> list[str]:
    """Comma-separated fields; Microsoft's capture ends each line with a trailing comma."""
    parts = line.rstrip("\r\n").split(",")
    if parts and parts[-1].strip() == "":
        parts = parts[:-1]
    return parts


class KinectV2Reader:
    """Reads a Kinect v2 CSV into the demonstration model."""

    name = "kinect_v2"

    def sniff(self, path: Path) -> bool:
        if path.suffix.lower() != ".csv":
            return False
        try:
            with path.open("rb") as fh:
                first = fh.readline(1 << 16).decode("utf-8", "replace")
        except OSError:
            return False
        return len(_fields(first)) == _FIELDS

    def read(self, path: Path, environment: EnvironmentModel | None) -> Demonstration:
        src = str(path)
        lines = read_text(path).splitlines()
        rows = []
        for i, line in enumerate(lines):
            if not line.strip():
                continue
            parts = _fields(line)
            if len(parts) != _FIELDS:
                raise BadInput(src, [(f"line {i + 1}", f"{len(parts)} fields, expected {_FIELDS} "
                                      "(timestamp + 25 joints × x, y, z, state): not a Kinect v2 body")])
            try:
                rows.append([_number(x) for x in parts])
            except ValueError as exc:
                raise BadInput(src, [(f"line {i + 1}", f"not a number: {exc}")]) from None
        if not rows:
            raise BadInput(src, [(TOP_LEVEL, "empty recording: no frames")])
        a = np.array(rows, float)
        ticks = a[:, 0]
        body = a[:, 1:].reshape(len(a), len(KINECT_V2_JOINTS), 4)
        states = body[:, :, 3]  # any other value (NaN, 7, 1e300) is "not tracked"
        conf = np.zeros(states.shape)
        for state, c in _STATE_CONFIDENCE.items():
            conf[states == state] = c
        T, pose_src = camera_pose(path, None)
        side = path.with_name(path.stem + ".instruction.txt")
        text = read_text(side).strip() if side.exists() else ""
        return assemble_demonstration(
            source=src, fmt=self.name, times_s=ticks * 1e-7,
            joint_names=[KINECT_V2_TO_AZURE[j] for j in KINECT_V2_JOINTS],
            positions_camera_m=body[:, :, :3], confidence=conf, T_world_camera=T, camera_pose_source=pose_src,
            native_units="m", native_frame="Kinect v2 camera space: x to the sensor's left, y up, z away",
            instruction=Instruction(text=text), scene=environment.scene if environment else None,
            place=lambda i: f"line {i + 1}", joints_place="line 1",
        )


@hookimpl
def lfo_bt_register_recording_formats(register) -> None:
    """Register the Kinect v2 CSV reader."""
    register("kinect_v2", KinectV2Reader())
