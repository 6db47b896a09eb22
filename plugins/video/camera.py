"""Camera intrinsics for a video: a calibration file, else a documented guess.

``--camera K.json`` accepts the shapes the SRTI recordings ship: ``{"camera_K": [9],
"width", "height", "marker_size", "marker_type", "marker_id"}`` (``marker_setting.json``),
``{"fx", "fy", "cx", "cy", "width", "height"}`` (``cameramodel.json``) or ``{"K": [[3×3]]}``.
A calibration made at another resolution is scaled to the video (same aspect ratio).
Without one, the focal length is taken as the frame's larger side (a ~53° horizontal field
of view, a common webcam/phone value) and the principal point as the image centre: the
metric scale then rests on the hand model (see :mod:`plugins.video.geometry`).

Lens distortion is ignored: the SRTI file's rational model is for the raw Azure Kinect
colour stream, and whether it applies to these re-encoded clips is not known.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo_bt.errors import BadInput

__all__ = ["Camera", "Marker", "load_camera", "default_camera"]


@dataclass(frozen=True)
class Marker:
    """A table marker: ArUco dictionary name, id, and side length [m]."""

    dictionary: str = "DICT_4X4_50"
    marker_id: int = 0
    size_m: float = 0.10


@dataclass(frozen=True)
class Camera:
    K: np.ndarray  #: 3×3 intrinsics at ``size`` [px]
    size: tuple[int, int]  #: (width, height) [px] the intrinsics are for
    source: str  #: the file, or "estimate: …"
    marker: Marker | None = None

    def scaled(self, width: int, height: int) -> "Camera":
        """The same camera at another resolution (the video's, or the processing size)."""
        sx, sy = width / self.size[0], height / self.size[1]
        K = self.K.copy()
        K[0] *= sx
        K[1] *= sy
        return Camera(K, (width, height), self.source, self.marker)

    @property
    def f(self) -> float:
        return float((self.K[0, 0] + self.K[1, 1]) / 2)


def default_camera(width: int, height: int) -> Camera:
    f = float(max(width, height))
    K = np.array([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1.0]])
    return Camera(K, (width, height), "estimate: focal length = the frame's larger side (~53° horizontal view)",
                  Marker())


def load_camera(path: str | Path, video_size: tuple[int, int]) -> Camera:
    """Read ``path`` and scale it to ``video_size``; BadInput naming the file and the key."""
    p = Path(path)
    src = str(p)
    try:
        data = json.loads(p.read_text())
    except OSError as exc:
        raise BadInput(src, f"cannot read the camera file: {exc.strerror or exc}") from exc
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInput(src, f"not JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise BadInput(src, "need a JSON object with camera_K, K or fx/fy/cx/cy")
    try:
        if "camera_K" in data:
            K = np.asarray(data["camera_K"], float).reshape(3, 3)
            where = "camera_K"
        elif "K" in data:
            K = np.asarray(data["K"], float).reshape(3, 3)
            where = "K"
        elif all(k in data for k in ("fx", "fy", "cx", "cy")):
            K = np.array([[data["fx"], 0, data["cx"]], [0, data["fy"], data["cy"]], [0, 0, 1]], float)
            where = "fx"
        else:
            raise BadInput(src, "no intrinsics: need camera_K (9 numbers), K (3×3) or fx, fy, cx, cy")
    except (TypeError, ValueError) as exc:
        raise BadInput(src, [("camera_K" if "camera_K" in data else "K", f"not a 3×3 matrix of numbers: {exc}")]) from exc
    if not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise BadInput(src, [(where, "focal lengths must be positive finite numbers")])
    w = int(data.get("width", video_size[0]))
    h = int(data.get("height", video_size[1]))
    if w <= 0 or h <= 0:
        raise BadInput(src, [("width", "must be positive")])
    if abs(w / h - video_size[0] / video_size[1]) > 0.02:
        raise BadInput(src, [("width", f"calibrated at {w}×{h}, but the video is {video_size[0]}×{video_size[1]}: "
                                        "another aspect ratio, another camera")])
    marker = Marker()
    if "marker_size" in data or "marker_type" in data or "marker_id" in data:
        try:
            marker = Marker(str(data.get("marker_type", "DICT_4X4_50")), int(data.get("marker_id", 0)),
                            float(data.get("marker_size", 0.10)))
        except (TypeError, ValueError) as exc:
            raise BadInput(src, [("marker_size", f"not a number: {exc}")]) from exc
        if not marker.size_m > 0:
            raise BadInput(src, [("marker_size", "must be positive [m]")])
    return Camera(K, (w, h), src, marker).scaled(*video_size)
