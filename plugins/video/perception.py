"""Perception of a plain video: MediaPipe Pose and Hands, frame by frame, offline.

MediaPipe **0.10.14** is the last release whose wheel carries the models of its legacy
solutions (``mp.solutions``); later releases download ``.task`` files at run time, which an
offline machine cannot.  Pose runs with ``model_complexity=1`` (the full model: ``0`` and
``2`` are not in the wheel and would be downloaded).  Pose and Hands run separately:
Holistic is slower and loses the hands far more often on these clips.

What comes out is plain arrays, NaN where nothing was detected — a gap is never a zero:

* ``pose_px`` (N, 33, 2) image landmarks [px], ``pose_vis`` (N, 33) visibility,
  ``pose_world`` (N, 33, 3) MediaPipe's metric landmarks (origin between the hips,
  camera-oriented axes x right, y down, z away) [m, MediaPipe's own scale];
* ``hand_px[side]`` (N, 21, 2) [px], ``hand_world[side]`` (N, 21, 3) [m, about the hand],
  ``hand_score[side]`` (N,) — ``side`` is the **person's own** hand: MediaPipe labels
  handedness as for a mirrored (selfie) image, so its "Left" is the person's right hand.

Frames are processed at :data:`PROCESS_RATE_HZ` (every k-th frame of the file) and at most
:data:`MAX_WIDTH_PX` wide: MediaPipe resizes to 256 px (pose) and 224 px (hands) internally,
so a smaller input loses nothing but decoding time.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo_bt.errors import BadInput

__all__ = ["PROCESS_RATE_HZ", "MAX_WIDTH_PX", "VideoInfo", "Perception", "open_video", "frames", "perceive",
           "mirrored_label_to_side"]

#: Rate at which frames are run through MediaPipe and the tracker [Hz] (every k-th frame).
PROCESS_RATE_HZ = 15.0
#: Frames wider than this are downscaled before perception [px].
MAX_WIDTH_PX = 640

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class VideoInfo:
    path: str
    width: int  #: of the file [px]
    height: int
    fps: float
    n_frames: int  #: frames decoded in the file
    stride: int  #: every stride-th frame is processed
    scale: float  #: processing size / file size

    @property
    def size_px(self) -> tuple[int, int]:
        """(width, height) of the processed frames [px]."""
        return int(round(self.width * self.scale)), int(round(self.height * self.scale))


@dataclass
class Perception:
    """Per processed frame: what MediaPipe found (NaN = not found)."""

    info: VideoInfo
    index: np.ndarray  #: (N,) frame numbers in the file
    t: np.ndarray  #: (N,) [s] from the first frame
    pose_px: np.ndarray
    pose_vis: np.ndarray
    pose_world: np.ndarray
    hand_px: dict[str, np.ndarray] = field(default_factory=dict)
    hand_world: dict[str, np.ndarray] = field(default_factory=dict)
    hand_score: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.t)

    def pose_found(self) -> np.ndarray:
        return np.isfinite(self.pose_px[:, 0, 0])

    def hand_found(self, side: str) -> np.ndarray:
        return np.isfinite(self.hand_px[side][:, 0, 0])


def mirrored_label_to_side(label: str) -> str:
    """MediaPipe's handedness label → the person's own side.

    MediaPipe assumes a mirrored (front-facing, selfie) image; these videos are not mirrored,
    so its "Left" is the person's right hand (145 of 153 detections on pick-place-can).
    """
    return "right" if label.lower().startswith("left") else "left"


def open_video(path: Path, rate_hz: float = PROCESS_RATE_HZ):
    """Open ``path`` with OpenCV and read its geometry; unreadable or empty → BadInput."""
    import cv2

    src = str(path)
    if not path.exists():
        raise BadInput(src, "no such file")
    cap = cv2.VideoCapture(src)
    if not cap.isOpened():
        raise BadInput(src, "unreadable video: OpenCV cannot open it (mp4, webm, avi, mov … with a codec FFmpeg knows)")
    ok, first = cap.read()
    if not ok or first is None:
        cap.release()
        raise BadInput(src, "empty video: OpenCV decodes no frame from it")
    h, w = first.shape[:2]
    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    if not np.isfinite(fps) or fps <= 1.0 or fps > 240.0:
        fps = 30.0
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
    cap.release()
    stride = max(1, int(round(fps / rate_hz))) if rate_hz > 0 else 1
    scale = min(1.0, MAX_WIDTH_PX / w)
    return VideoInfo(src, w, h, fps, n, stride, scale)


def frames(info: VideoInfo, every: int | None = None, scaled: bool = True) -> Iterator[tuple[int, np.ndarray]]:
    """(frame number, BGR image) of every ``every``-th frame (default: the processing stride)."""
    import cv2

    step = every or info.stride
    cap = cv2.VideoCapture(info.path)
    i = 0
    try:
        while True:
            if i % step:
                if not cap.grab():
                    break
                i += 1
                continue
            ok, img = cap.read()
            if not ok or img is None:
                break
            if scaled and info.scale < 1.0:
                img = cv2.resize(img, info.size_px, interpolation=cv2.INTER_AREA)
            yield i, img
            i += 1
    finally:
        cap.release()


def perceive(info: VideoInfo, progress: Progress | None = None) -> Perception:
    """Run MediaPipe Pose and Hands over the processed frames of ``info``."""
    import warnings

    import cv2
    import mediapipe as mp

    # MediaPipe 0.10.14 (the last with its models in the wheel) calls a protobuf API that
    # protobuf 4.25 deprecates, and says so on every `lfo-bt encode` of a video: not the user's business
    warnings.filterwarnings("ignore", message=r"SymbolDatabase\.GetPrototype\(\) is deprecated", category=UserWarning)

    w, h = info.size_px
    total = (info.n_frames + info.stride - 1) // info.stride if info.n_frames else 0
    idx, P, V, W = [], [], [], []
    H = {s: [] for s in ("right", "left")}
    HW = {s: [] for s in ("right", "left")}
    HS = {s: [] for s in ("right", "left")}
    nan2 = np.full((33, 2), np.nan)
    with mp.solutions.pose.Pose(static_image_mode=False, model_complexity=1, smooth_landmarks=True,
                                min_detection_confidence=0.5, min_tracking_confidence=0.5) as pose, \
            mp.solutions.hands.Hands(static_image_mode=False, max_num_hands=2, model_complexity=1,
                                     min_detection_confidence=0.5, min_tracking_confidence=0.5) as hands:
        for k, (i, img) in enumerate(frames(info)):
            rgb = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
            rgb.flags.writeable = False
            r = pose.process(rgb)
            if r.pose_landmarks is not None:
                lm = r.pose_landmarks.landmark
                P.append(np.array([[p.x * w, p.y * h] for p in lm]))
                V.append(np.array([p.visibility for p in lm]))
                wl = r.pose_world_landmarks.landmark
                W.append(np.array([[p.x, p.y, p.z] for p in wl]))
            else:
                P.append(nan2)
                V.append(np.zeros(33))
                W.append(np.full((33, 3), np.nan))
            rh = hands.process(rgb)
            got: dict[str, tuple[float, np.ndarray, np.ndarray]] = {}
            if rh.multi_hand_landmarks:
                for lms, wlms, hd in zip(rh.multi_hand_landmarks, rh.multi_hand_world_landmarks or [None] * 9,
                                         rh.multi_handedness):
                    c = hd.classification[0]
                    side = mirrored_label_to_side(c.label)
                    if side in got and got[side][0] >= c.score:
                        continue  # two hands labelled alike: keep the surer one
                    px = np.array([[p.x * w, p.y * h] for p in lms.landmark])
                    wd = np.array([[p.x, p.y, p.z] for p in wlms.landmark]) if wlms is not None else np.full((21, 3), np.nan)
                    got[side] = (float(c.score), px, wd)
            for s in ("right", "left"):
                if s in got:
                    HS[s].append(got[s][0])
                    H[s].append(got[s][1])
                    HW[s].append(got[s][2])
                else:
                    HS[s].append(0.0)
                    H[s].append(np.full((21, 2), np.nan))
                    HW[s].append(np.full((21, 3), np.nan))
            idx.append(i)
            if progress is not None:
                progress("perception", k + 1, max(total, k + 1))
    if not idx:
        raise BadInput(info.path, "empty video: OpenCV decodes no frame from it")
    index = np.array(idx)
    return Perception(
        info=info, index=index, t=index / info.fps, pose_px=np.array(P), pose_vis=np.array(V), pose_world=np.array(W),
        hand_px={s: np.array(H[s]) for s in H}, hand_world={s: np.array(HW[s]) for s in HW},
        hand_score={s: np.array(HS[s]) for s in HS},
    )
