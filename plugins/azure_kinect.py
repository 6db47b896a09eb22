"""Recording format: Azure Kinect body-tracking JSON, as the SDK's offline processor writes it.

Layout (``Azure-Kinect-Samples/body-tracking-samples/offline_processor``)::

    {"joint_names": [...32...], "bone_list": [...],
     "frames": [{"frame_id": 0, "timestamp_usec": 0, "num_bodies": 1,
                 "bodies": [{"body_id": 1, "joint_positions": [[x, y, z] × 32],
                             "joint_orientations": [[w, x, y, z] × 32],
                             "joint_confidence": [0..3 × 32]}]}]}

Positions are millimetres in the depth camera frame (x right, y down, z forward, as seen
from the camera).  ``joint_confidence`` (k4abt levels NONE/LOW/MEDIUM/HIGH = 0..3) is
optional: some forks of the offline processor write it, the original does not.

lfo-bt reads one optional extension object, ``"lfo_bt"``, that a real capture rig can
add beside the offline processor's output and that ``lfo-bt synth`` writes::

    "lfo_bt": {"instruction": "Open the fridge.", "words": [{"word", "t_start", "t_end"}],
               "scene": "kitchen", "T_world_camera": [[4×4, metres]],
               "object_tracks": [{"name", "t": [s], "positions": [[x, y, z] mm, camera]}]}

Without ``T_world_camera`` (and no ``<file>.camera.json`` sidecar) positions stay in the
camera frame (identity transform).  With several bodies, the ``body_id`` seen in most
frames is the demonstrator; a frame without it counts as a dropout.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np

from lfo_bt import hookimpl
from lfo_bt.encoder.recording import assemble_demonstration, camera_pose
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS, Demonstration, Instruction, ObjectTrack, WordStamp
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["AzureKinectReader", "lfo_bt_register_recording_formats", "CONFIDENCE_LEVELS"]

#: k4abt confidence level → confidence in [0, 1].
CONFIDENCE_LEVELS = {0: 0.0, 1: 0.5, 2: 1.0, 3: 1.0}


class AzureKinectReader:
    """Reads Azure Kinect offline-processor JSON into the demonstration model."""

    name = "azure_kinect"

    def sniff(self, path: Path) -> bool:
        if path.suffix.lower() != ".json":
            return False
        try:
            with path.open() as fh:
                head = fh.read(65536)
        except (OSError, UnicodeDecodeError):
            return False
        return '"frames"' in head and ('"bodies"' in head or '"joint_names"' in head or '"frames": []' in head)

    def read(self, path: Path, environment: EnvironmentModel | None) -> Demonstration:
        src = str(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise BadInput(src, str(exc)) from exc
        if not isinstance(data, dict) or not isinstance(data.get("frames"), list):
            raise BadInput(src, [("frames", "missing: not an Azure Kinect body-tracking file")])
        frames = data["frames"]
        if not frames:
            raise BadInput(src, [("frames", "empty recording: no frames")])
        names = data.get("joint_names", list(AZURE_KINECT_JOINTS))
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise BadInput(src, [("joint_names", "must be a list of joint names")])
        names = [n.upper() for n in names]
        ext = data.get("lfo_bt") or {}
        if not isinstance(ext, dict):
            raise BadInput(src, [("lfo_bt", "must be an object")])

        ids = Counter(b.get("body_id") for f in frames if isinstance(f, dict)
                      for b in (f.get("bodies") or []) if isinstance(b, dict))
        person = ids.most_common(1)[0][0] if ids else None
        J = len(names)
        P = np.full((len(frames), J, 3), np.nan)
        C = np.zeros((len(frames), J))
        t = np.empty(len(frames))
        for i, f in enumerate(frames):
            if not isinstance(f, dict) or "timestamp_usec" not in f:
                raise BadInput(src, [(f"frames[{i}]", "no timestamp_usec")])
            try:
                t[i] = float(f["timestamp_usec"]) * 1e-6
            except (TypeError, ValueError) as exc:
                raise BadInput(src, [(f"frames[{i}].timestamp_usec", "not a number")]) from exc
            bodies = [b for b in (f.get("bodies") or []) if isinstance(b, dict) and b.get("body_id") == person]
            if not bodies:
                continue
            b = bodies[0]
            k = (f.get("bodies") or []).index(b)
            jp = b.get("joint_positions")
            try:
                arr = np.array(jp, float)
            except (TypeError, ValueError) as exc:
                raise BadInput(src, [(f"frames[{i}].bodies[{k}].joint_positions", "not a list of [x, y, z] numbers")]) from exc
            if arr.shape != (J, 3):
                raise BadInput(src, [(f"frames[{i}].bodies[{k}].joint_positions",
                                      f"shape {list(arr.shape)}, expected [{J}, 3] for {J} joint names: not a body")])
            P[i] = arr * 1e-3
            conf = b.get("joint_confidence")
            if conf is None:
                C[i] = 1.0
            else:
                c = np.array(conf, float).reshape(-1)
                if c.shape != (J,):
                    raise BadInput(src, [(f"frames[{i}].bodies[{k}].joint_confidence", f"expected {J} levels")])
                C[i] = [CONFIDENCE_LEVELS.get(int(x), 0.0) if np.isfinite(x) else 0.0 for x in c]

        T, pose_src = camera_pose(path, ext.get("T_world_camera"))
        instruction = self._instruction(src, ext)
        tracks = self._tracks(src, ext, T, t[0] if len(t) else 0.0)
        scene = ext.get("scene") or (environment.scene if environment else None)
        return assemble_demonstration(
            source=src, fmt=self.name, times_s=t, joint_names=names, positions_camera_m=P, confidence=C,
            T_world_camera=T, camera_pose_source=pose_src, native_units="mm",
            native_frame="Azure Kinect depth camera: x right, y down, z forward",
            instruction=instruction, scene=scene, objects=tracks,
        )

    @staticmethod
    def _instruction(src: str, ext: dict) -> Instruction:
        text = ext.get("instruction", "")
        if not isinstance(text, str):
            raise BadInput(src, [("lfo_bt.instruction", "must be a string")])
        words = ext.get("words")
        try:
            stamps = [WordStamp(**w) for w in words] if words else None
        except (TypeError, ValueError) as exc:
            raise BadInput(src, [("lfo_bt.words", str(exc))]) from exc
        return Instruction(text=text, words=stamps)

    @staticmethod
    def _tracks(src: str, ext: dict, T: np.ndarray, t0: float) -> list[ObjectTrack]:
        out = []
        for n, tr in enumerate(ext.get("object_tracks") or []):
            try:
                pos = np.array(tr["positions"], float).reshape(-1, 3) * 1e-3
                ts = np.array(tr["t"], float)
                pos = pos @ T[:3, :3].T + T[:3, 3]
                out.append(ObjectTrack(name=str(tr["name"]), t=ts.tolist(), positions=[tuple(p) for p in pos.tolist()]))
            except (KeyError, TypeError, ValueError) as exc:
                raise BadInput(src, [(f"lfo_bt.object_tracks[{n}]", f"need name, t [s], positions [mm]: {exc}")]) from exc
        return out


@hookimpl
def lfo_bt_register_recording_formats(register) -> None:
    """Register the Azure Kinect body-tracking JSON reader."""
    register("azure_kinect", AzureKinectReader())
