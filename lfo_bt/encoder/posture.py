"""Per-frame arm postures of a demonstration (paper Sec. III-B), the posture skill parameter.

For every frame: the body frame from spine and shoulders
(:func:`lfo_bt.model.posture.body_frame`), the four arm-segment directions in it, each
digitized to one of the 26 directions, the pair of each arm checked against the table of
possible postures (:func:`lfo_bt.model.posture.filter_implausible`), and finally a short
majority (mode) filter over time, because a code that flickers for one frame between two
neighbours is sensor noise, not a posture the robot should copy.

Conventions are those of :mod:`lfo_bt.model.posture` and nowhere else: "left" is the
demonstrator's own left, taken from the joint labels, never from a camera axis.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from lfo_bt.model.demonstration import Demonstration
from lfo_bt.model.posture import (
    SEGMENT_JOINTS,
    ArmSegment,
    Direction,
    PostureFrame,
    PostureSequence,
    body_frame,
    direction_matrix,
    is_possible,
    filter_implausible,
)

__all__ = [
    "SEGMENTS",
    "BODY_FRAME_JOINTS",
    "body_axes",
    "PostureEncoder",
    "segment_directions",
    "digitize_sectors",
]

#: Segment order of every (T, 4) code array here.
SEGMENTS: tuple[ArmSegment, ...] = (
    ArmSegment.RIGHT_UPPER_ARM, ArmSegment.RIGHT_FOREARM, ArmSegment.LEFT_UPPER_ARM, ArmSegment.LEFT_FOREARM,
)
#: Joints that span the body frame: the spine point, left and right shoulder (see :func:`body_axes`).
BODY_FRAME_JOINTS: tuple[str, str, str] = ("SPINE_NAVEL", "SHOULDER_LEFT", "SHOULDER_RIGHT")

_CODES, _MATRIX = direction_matrix()


def body_axes(demo: Demonstration) -> np.ndarray:
    """Body frame per frame, (T, 3, 3), columns forward / left / up in world.

    Which points span "the plane through spine and shoulders" (Fig. 3a) is decided here:
    the two shoulders and the middle of the spine (``SPINE_NAVEL``, Kinect v2's SpineMid),
    with *left* exactly along the shoulder line and *up* perpendicular to it inside that
    plane — the frame of Microsoft's LabanotationSuite (``labanProcessor.py``), which is
    what the reference Labanotation of ``data/kinect-v2-gestures`` was computed in.  We get
    it from :func:`lfo_bt.model.posture.body_frame` by handing it the foot of the
    perpendicular from the spine point onto the shoulder line's normal as the spine base:
    the pelvis-to-chest vector instead tilts with the hips and moved 12–45 % of the
    reference forearm codes (hanging arms read as ``place-low`` instead of ``forward-low``).
    """
    sl, sr, spine = demo.positions("SHOULDER_LEFT"), demo.positions("SHOULDER_RIGHT"), demo.positions(BODY_FRAME_JOINTS[0])
    mid = (sl + sr) / 2
    across = sl - sr
    across_u = across / np.linalg.norm(across, axis=1, keepdims=True)
    down = spine - mid
    down_perp = down - np.sum(down * across_u, axis=1, keepdims=True) * across_u
    base = mid + down_perp
    return np.stack([body_frame(base[i], mid[i], sl[i], sr[i]) for i in range(len(mid))])


def segment_directions(demo: Demonstration) -> np.ndarray:
    """Body-frame unit direction of each arm segment per frame, (T, 4, 3), order :data:`SEGMENTS`."""
    R = body_axes(demo)  # (T, 3, 3)
    out = np.empty((len(R), len(SEGMENTS), 3))
    for k, seg in enumerate(SEGMENTS):
        a, b = SEGMENT_JOINTS[seg]
        v = demo.positions(b) - demo.positions(a)  # world
        out[:, k] = np.einsum("tji,tj->ti", R, v)  # R.T @ v per frame
    n = np.linalg.norm(out, axis=2, keepdims=True)
    return out / np.where(n > 1e-9, n, 1.0)


def _digitize_many(v: np.ndarray) -> np.ndarray:
    """Index into the 26 codes of the largest dot product, for (..., 3) vectors."""
    return np.argmax(v @ _MATRIX.T, axis=-1)


def digitize_sectors(v: np.ndarray) -> Direction:
    """Microsoft LabanotationSuite's digitizer, for comparison only: levels split at 22.5°,
    67.5°, 112.5°, 157.5° from straight up; azimuth in 45° sectors centred on the 8
    horizontal directions.  Ours (:func:`lfo_bt.model.posture.digitize`) takes the largest
    dot product, which differs near sector corners."""
    x, y, z = (float(c) for c in v)
    polar = math.degrees(math.atan2(math.hypot(x, y), z))
    if polar < 22.5:
        return Direction("place-high")
    if polar >= 157.5:
        return Direction("place-low")
    level = "high" if polar < 67.5 else "middle" if polar < 112.5 else "low"
    az = math.degrees(math.atan2(y, x)) % 360.0
    names = ["forward", "left-forward", "left", "left-backward", "backward", "right-backward", "right", "right-forward"]
    return Direction(f"{names[int(((az + 22.5) % 360.0) // 45.0)]}-{level}")


class PostureEncoder:
    """Turns a demonstration's skeleton into per-frame 26-direction arm postures.

    ``smooth_frames`` is the full width of the majority filter [frames]; 1 disables it.
    """

    def __init__(self, smooth_frames: int = 5, filter_table: bool = True):
        self.smooth_frames = max(1, int(smooth_frames))
        self.filter_table = filter_table

    def codes(self, demo: Demonstration) -> np.ndarray:
        """(T, 4) code indices into ``direction_matrix()`` order, filtered and smoothed."""
        dirs = segment_directions(demo)
        idx = _digitize_many(dirs)  # (T, 4)
        if self.filter_table:
            for t in range(len(idx)):
                for side, (ku, kf) in (("right", (0, 1)), ("left", (2, 3))):
                    if not is_possible(side, _CODES[idx[t, ku]], _CODES[idx[t, kf]]):
                        cu, cf = filter_implausible(side, dirs[t, ku], dirs[t, kf])
                        idx[t, ku], idx[t, kf] = _CODES.index(cu), _CODES.index(cf)
        if self.smooth_frames > 1:
            idx = self._mode_filter(idx)
        return idx

    def _mode_filter(self, idx: np.ndarray) -> np.ndarray:
        """Majority over a centred window per segment; ties keep the frame's own code."""
        h = self.smooth_frames // 2
        out = idx.copy()
        T = len(idx)
        for k in range(idx.shape[1]):
            col = idx[:, k]
            changes = np.flatnonzero(np.diff(col)) + 1
            if changes.size == 0:
                continue
            for t in range(T):
                lo, hi = max(0, t - h), min(T, t + h + 1)
                win = col[lo:hi]
                if np.all(win == col[t]):
                    continue
                (best, n), *rest = Counter(win.tolist()).most_common()
                if n > np.count_nonzero(win == col[t]):
                    out[t, k] = best
        return out

    def encode(self, demo: Demonstration, start: int = 0, stop: int | None = None) -> PostureSequence:
        """Postures of frames [start, stop) as the task model stores them (times from demo start)."""
        return self.sequence(demo, self.codes(demo), start, stop)

    @staticmethod
    def sequence(demo: Demonstration, idx: np.ndarray, start: int = 0, stop: int | None = None) -> PostureSequence:
        """Wrap precomputed code indices of frames [start, stop) into a :class:`PostureSequence`."""
        t = demo.times()
        stop = len(t) if stop is None else stop
        frames = [
            PostureFrame.model_construct(
                t=float(t[i]),
                right_upper_arm=_CODES[idx[i, 0]], right_forearm=_CODES[idx[i, 1]],
                left_upper_arm=_CODES[idx[i, 2]], left_forearm=_CODES[idx[i, 3]],
            )
            for i in range(start, stop)
        ]
        return PostureSequence.model_construct(frames=frames)
