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

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from lfo_bt import hookimpl
from lfo_bt.encoder.recording import assemble_demonstration, camera_pose, numbers
from lfo_bt.errors import BadInput
from lfo_bt.fileio import read_json
from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS, Demonstration, Instruction, ObjectTrack, WordStamp
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.scene import scene_names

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
            with path.open("rb") as fh:
                head = fh.read(65536).decode("utf-8", "replace")
        except OSError:
            return False
        return '"frames"' in head and ('"bodies"' in head or '"joint_names"' in head or '"frames": []' in head)

    def read(self, path: Path, environment: EnvironmentModel | None) -> Demonstration:
        src = str(path)
        data = read_json(path)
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

        bodies_of = [self._bodies(src, i, f) for i, f in enumerate(frames)]
        ids = Counter(b["body_id"] for bodies in bodies_of for b in bodies)
        person = ids.most_common(1)[0][0] if ids else None
        J = len(names)
        P = np.full((len(frames), J, 3), np.nan)
        C = np.zeros((len(frames), J))
        t = np.empty(len(frames))
        for i, f in enumerate(frames):
            ts = f["timestamp_usec"]
            if not isinstance(ts, (int, float)) or isinstance(ts, bool):
                raise BadInput(src, [(f"frames[{i}].timestamp_usec", f"must be a number [µs], not {type(ts).__name__}")])
            t[i] = float(ts) * 1e-6
            if not np.isfinite(t[i]):
                raise BadInput(src, [(f"frames[{i}].timestamp_usec", "not a finite number (more digits than a float holds?)")])
            mine = [(k, b) for k, b in enumerate(bodies_of[i]) if b["body_id"] == person]
            if not mine:
                continue
            k, b = mine[0]
            where = f"frames[{i}].bodies[{k}]"
            jp = b.get("joint_positions")
            if isinstance(jp, list) and len(jp) != J and all(isinstance(x, list) for x in jp):
                raise BadInput(src, [(f"{where}.joint_positions",
                                      f"shape [{len(jp)}, 3], expected [{J}, 3] for {J} joint names: not a body")])
            P[i] = numbers(jp, (J, 3), src, f"{where}.joint_positions",
                           f"[{J}, 3] numbers (x, y, z [mm] per joint): not a body") * 1e-3
            conf = b.get("joint_confidence")
            if conf is None:
                C[i] = 1.0
            else:
                c = numbers(conf, (J,), src, f"{where}.joint_confidence", f"{J} confidence levels 0..3")
                C[i] = [CONFIDENCE_LEVELS.get(int(x), 0.0) if np.isfinite(x) else 0.0 for x in c]

        T, pose_src = camera_pose(path, ext.get("T_world_camera"))
        instruction = self._instruction(src, ext)
        tracks = self._tracks(src, ext, T, t[0] if len(t) else 0.0)
        scene = ext.get("scene")
        if scene is not None and (not isinstance(scene, str) or not scene):
            raise BadInput(src, [("lfo_bt.scene", f"must be a scene name (a string), not {type(scene).__name__}")])
        if scene and environment is None and scene not in scene_names() and not scene.endswith((".py", ".json")):
            raise BadInput(src, [("lfo_bt.scene", f"unknown scene {scene!r}; known: {', '.join(scene_names()) or 'none'}"
                                                  " (or pass --scene NAME|environment.json)")])
        scene = scene or (environment.scene if environment else None)
        return assemble_demonstration(
            source=src, fmt=self.name, times_s=t, joint_names=names, positions_camera_m=P, confidence=C,
            T_world_camera=T, camera_pose_source=pose_src, native_units="mm",
            native_frame="Azure Kinect depth camera: x right, y down, z forward",
            instruction=instruction, scene=scene, objects=tracks,
        )

    @staticmethod
    def _bodies(src: str, i: int, f: Any) -> list[dict]:
        """Frame ``i``'s bodies, each checked to be an object with an integer ``body_id``."""
        if not isinstance(f, dict) or "timestamp_usec" not in f:
            raise BadInput(src, [(f"frames[{i}]", "no timestamp_usec")])
        bodies = f.get("bodies")
        if bodies is None:
            return []
        if not isinstance(bodies, list):
            raise BadInput(src, [(f"frames[{i}].bodies", f"must be a list of bodies, not {type(bodies).__name__}")])
        for k, b in enumerate(bodies):
            if not isinstance(b, dict):
                raise BadInput(src, [(f"frames[{i}].bodies[{k}]", f"must be an object, not {type(b).__name__}")])
            bid = b.get("body_id")
            if not isinstance(bid, int) or isinstance(bid, bool):
                raise BadInput(src, [(f"frames[{i}].bodies[{k}].body_id", f"must be an integer, not {type(bid).__name__}")])
        return bodies

    @staticmethod
    def _instruction(src: str, ext: dict) -> Instruction:
        text = ext.get("instruction", "")
        if not isinstance(text, str):
            raise BadInput(src, [("lfo_bt.instruction", "must be a string")])
        words = ext.get("words")
        if words is not None and not isinstance(words, list):
            raise BadInput(src, [("lfo_bt.words", "must be a list of {word, t_start, t_end}")])
        stamps = []
        for n, w in enumerate(words or []):
            if not isinstance(w, dict):
                raise BadInput(src, [(f"lfo_bt.words[{n}]", "must be an object {word, t_start, t_end}")])
            try:
                stamps.append(WordStamp.model_validate(w))
            except ValidationError as exc:
                e = exc.errors()[0]
                raise BadInput(src, [(f"lfo_bt.words[{n}]." + ".".join(map(str, e["loc"])), e["msg"])]) from None
        return Instruction(text=text, words=stamps or None)

    @staticmethod
    def _tracks(src: str, ext: dict, T: np.ndarray, t0: float) -> list[ObjectTrack]:
        tracks = ext.get("object_tracks") or []
        if not isinstance(tracks, list):
            raise BadInput(src, [("lfo_bt.object_tracks", f"must be a list of tracks, not {type(tracks).__name__}")])
        out = []
        for n, tr in enumerate(tracks):
            where = f"lfo_bt.object_tracks[{n}]"
            if not isinstance(tr, dict) or not isinstance(tr.get("name"), str):
                raise BadInput(src, [(where, "need name, t [s], positions [mm]")])
            ts = numbers(tr.get("t"), (None,), src, f"{where}.t", "a list of times [s]")
            pos = numbers(tr.get("positions"), (None, 3), src, f"{where}.positions", "a list of [x, y, z] [mm]")
            if len(ts) != len(pos):
                raise BadInput(src, [(where, f"{len(ts)} times but {len(pos)} positions")])
            if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(pos))):
                raise BadInput(src, [(where, "times and positions must be finite numbers")])
            pos = pos * 1e-3 @ T[:3, :3].T + T[:3, 3]
            out.append(ObjectTrack(name=tr["name"], t=ts.tolist(), positions=[tuple(p) for p in pos.tolist()]))
        return out


@hookimpl
def lfo_bt_register_recording_formats(register) -> None:
    """Register the Azure Kinect body-tracking JSON reader."""
    register("azure_kinect", AzureKinectReader())
