"""The overlay: the video with what the encoder saw drawn on it.

Skeleton (MediaPipe Pose), both hands (the manipulating one thicker), the tracked object's
box (green while the hand is in contact with it, grey otherwise), the grasp and release
moments (a banner for half a second), and the task the encoder laid over the current time.
People check an encoding by watching it; ``--overlay OUT.mp4`` writes it at the processed
frame rate, and :func:`overlay_frame` gives one frame for a PNG.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from plugins.video.hands import HandTrack
from plugins.video.objects import ObjectTrack2D
from plugins.video.perception import Perception, frames

__all__ = ["OverlayData", "draw", "write_overlay", "overlay_frame"]

_POSE_EDGES = [(11, 12), (11, 13), (13, 15), (12, 14), (14, 16), (11, 23), (12, 24), (23, 24), (23, 25), (24, 26),
               (25, 27), (26, 28), (0, 11), (0, 12)]
_HAND_EDGES = [(0, 1), (1, 2), (2, 3), (3, 4), (0, 5), (5, 6), (6, 7), (7, 8), (5, 9), (9, 10), (10, 11), (11, 12),
               (9, 13), (13, 14), (14, 15), (15, 16), (13, 17), (17, 18), (18, 19), (19, 20), (0, 17)]


@dataclass
class OverlayData:
    per: Perception
    hands: dict[str, HandTrack]
    manipulating: str
    obj: ObjectTrack2D | None
    contact: np.ndarray | None = None  #: (N,) bool
    events: list[tuple[float, str]] = field(default_factory=list)  #: (t [s], label) grasp / release
    tasks: list[tuple[float, float, str]] = field(default_factory=list)  #: (t_start, t_end, name)
    title: str = ""


def draw(img: np.ndarray, data: OverlayData, k: int) -> np.ndarray:
    import cv2

    out = img.copy()
    h, w = out.shape[:2]
    s = max(1, int(round(w / 640)))
    P = data.per.pose_px[k]
    if np.isfinite(P[0, 0]):
        for a, b in _POSE_EDGES:
            if data.per.pose_vis[k, a] > 0.3 and data.per.pose_vis[k, b] > 0.3:
                cv2.line(out, tuple(int(v) for v in P[a]), tuple(int(v) for v in P[b]), (255, 200, 0), 2 * s)
    for side, tr in data.hands.items():
        if not tr.found[k]:
            continue
        col = (0, 0, 255) if side == "right" else (255, 0, 0)
        thick = 2 * s if side == data.manipulating else s
        for a, b in _HAND_EDGES:
            cv2.line(out, tuple(int(v) for v in tr.px[k, a]), tuple(int(v) for v in tr.px[k, b]), col, thick)
        cv2.putText(out, side, tuple(int(v) for v in tr.px[k, 0] + [4, 14]), cv2.FONT_HERSHEY_SIMPLEX, 0.4 * s, col, s)
    if data.obj is not None and np.isfinite(data.obj.box[k, 0]):
        x, y, bw, bh = data.obj.box[k]
        touching = data.contact is not None and bool(data.contact[k])
        cv2.rectangle(out, (int(x), int(y)), (int(x + bw), int(y + bh)), (0, 220, 0) if touching else (160, 160, 160),
                      2 * s)
    t = float(data.per.t[k])
    task = next((n for a, b, n in data.tasks if a <= t <= b), "")
    cv2.rectangle(out, (0, 0), (w, 22 * s), (0, 0, 0), -1)
    cv2.putText(out, f"{t:5.2f} s  frame {int(data.per.index[k])}  {task}", (4, 16 * s), cv2.FONT_HERSHEY_SIMPLEX,
                0.5 * s, (255, 255, 255), s)
    for te, label in data.events:
        if 0 <= t - te < 0.5:
            cv2.rectangle(out, (0, h - 30 * s), (w, h), (0, 140, 255), -1)
            cv2.putText(out, label.upper(), (8, h - 9 * s), cv2.FONT_HERSHEY_SIMPLEX, 0.7 * s, (0, 0, 0), 2 * s)
    return out


def write_overlay(data: OverlayData, out: Path) -> None:
    """Write the overlay video (MP4, H.264 through imageio-ffmpeg) atomically."""
    import imageio_ffmpeg

    w, h = data.per.info.size_px
    w2, h2 = w - w % 2, h - h % 2
    tmp = out.with_name(out.name + ".part.mp4")
    fps = data.per.info.fps / data.per.info.stride
    writer = imageio_ffmpeg.write_frames(str(tmp), (w2, h2), fps=fps, macro_block_size=1, quality=6)
    writer.send(None)
    try:
        for k, (_, img) in enumerate(frames(data.per.info)):
            if k >= data.per.n:
                break
            rgb = draw(img, data, k)[:h2, :w2, ::-1]
            writer.send(np.ascontiguousarray(rgb))
    finally:
        writer.close()
    tmp.replace(out)


def overlay_frame(data: OverlayData, frame_numbers: Sequence[int]) -> list[np.ndarray]:
    """Overlay images (BGR) of the processed frames nearest to ``frame_numbers`` (file numbering)."""
    want = {int(np.argmin(np.abs(data.per.index - f))) for f in frame_numbers}
    got = {}
    for k, (_, img) in enumerate(frames(data.per.info)):
        if k in want:
            got[k] = draw(img, data, k)
        if len(got) == len(want):
            break
    return [got[k] for k in sorted(got)]
