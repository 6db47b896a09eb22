"""The person's two hands, from MediaPipe's per-frame detections.

MediaPipe labels each detection "Left"/"Right" for a mirrored image, and on a hand seen
from the back, from the side or half hidden, it flips the label from frame to frame (on the
drawer clip, 110 of the 230 detections of the one visible hand say "Left").  So labels are
not trusted frame by frame: detections are chained into two tracks by image continuity, and
each track takes the side its detections vote for (un-mirrored), weighted by score.

Per track and frame (NaN where the hand was not found):

* ``palm_px`` — the palm centre (wrist and the four finger bases) [px];
* ``length_px`` — the hand length wrist → middle-finger base [px], the image's yardstick;
* ``aperture`` — mean fingertip-to-palm distance over the hand length, from MediaPipe's
  metric hand landmarks (view-independent): ~1 for an open hand, ~0.7 for a grip;
* ``t_cam`` — the hand's position in the camera frame [m]: the translation that projects
  MediaPipe's metric hand landmarks onto the image ones (their orientation is the camera's,
  so only the translation is unknown; 42 linear equations, 3 unknowns).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plugins.video.perception import Perception

__all__ = ["HandTrack", "hand_tracks", "PALM", "TIPS", "translation_from_landmarks"]

PALM = [0, 5, 9, 13, 17]
TIPS = [4, 8, 12, 16, 20]
_LINK_HL = 3.0  #: a detection continues a track if within this many hand lengths …
_LINK_S = 1.0  #: … of where the track was seen, at most this long ago [s]


@dataclass
class HandTrack:
    side: str  #: the person's own
    px: np.ndarray  #: (N, 21, 2) [px]
    world: np.ndarray  #: (N, 21, 3) MediaPipe's metric hand landmarks [m]
    score: np.ndarray  #: (N,) handedness score (0 where not found)
    votes: float  #: signed vote for this side (for the record)

    @property
    def found(self) -> np.ndarray:
        return np.isfinite(self.px[:, 0, 0])

    @property
    def palm_px(self) -> np.ndarray:
        return self.px[:, PALM].mean(axis=1)

    @property
    def length_px(self) -> np.ndarray:
        return np.linalg.norm(self.px[:, 9] - self.px[:, 0], axis=1)

    @property
    def aperture(self) -> np.ndarray:
        W = self.world
        palm = W[:, PALM].mean(axis=1)
        L = np.linalg.norm(W[:, 9] - W[:, 0], axis=1)
        return np.linalg.norm(W[:, [8, 12, 16, 20]] - palm[:, None], axis=2).mean(axis=1) / L

    def camera_positions(self, K: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """(N, 21, 3) hand landmarks in the camera frame [m] (NaN where not found).

        ``scale`` multiplies MediaPipe's metric hand (an average adult hand) before the
        translation is solved: depth scales with it.
        """
        out = np.full(self.world.shape, np.nan)
        for k in np.flatnonzero(self.found & np.all(np.isfinite(self.world[:, :, 0]), axis=1)):
            X = self.world[k] * scale
            t = translation_from_landmarks(self.px[k], X, K)
            if t is not None:
                out[k] = X + t
        return out


def translation_from_landmarks(px: np.ndarray, X: np.ndarray, K: np.ndarray) -> np.ndarray | None:
    """The t that makes ``K (X + t)`` project onto ``px``, least squares; None if behind the camera."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    du, dv = px[:, 0] - cx, px[:, 1] - cy
    n = len(px)
    A = np.zeros((2 * n, 3))
    b = np.zeros(2 * n)
    A[0::2, 0], A[0::2, 2], b[0::2] = fx, -du, du * X[:, 2] - fx * X[:, 0]
    A[1::2, 1], A[1::2, 2], b[1::2] = fy, -dv, dv * X[:, 2] - fy * X[:, 1]
    t, *_ = np.linalg.lstsq(A, b, rcond=None)
    if not np.all(np.isfinite(t)) or t[2] <= 0.05:
        return None
    return t


def hand_tracks(per: Perception) -> dict[str, HandTrack]:
    """Two hand tracks keyed by the person's own side ("right", "left")."""
    N = per.n
    tracks = [dict(px=np.full((N, 21, 2), np.nan), world=np.full((N, 21, 3), np.nan), score=np.zeros(N),
                   vote=0.0, last=None, last_t=-1e9) for _ in range(2)]
    for k in range(N):
        dets = []
        for side in ("right", "left"):
            if np.isfinite(per.hand_px[side][k, 0, 0]):
                dets.append((per.hand_score[side][k], side, per.hand_px[side][k], per.hand_world[side][k]))
        dets.sort(key=lambda d: -d[0])
        if len(dets) == 2:
            # one hand found twice (once under each label): keep the surer detection
            a, b = dets[0][2], dets[1][2]
            hl = max(float(np.linalg.norm(a[9] - a[0])), 1.0)
            if float(np.linalg.norm(a[PALM].mean(axis=0) - b[PALM].mean(axis=0))) < 0.5 * hl:
                dets = dets[:1]
        free = [0, 1]
        for score, side, px, wd in dets:
            palm = px[PALM].mean(axis=0)
            hl = max(float(np.linalg.norm(px[9] - px[0])), 1.0)
            live = [i for i in free if tracks[i]["last"] is not None and per.t[k] - tracks[i]["last_t"] <= _LINK_S]
            near = [(float(np.linalg.norm(tracks[i]["last"] - palm)) / hl, i) for i in live]
            near = [x for x in near if x[0] <= _LINK_HL]
            if near:
                i = min(near)[1]
            else:
                # a new hand: the track that is empty or lost longest, preferring one that voted for this label
                sign = 1.0 if side == "right" else -1.0
                i = min(free, key=lambda j: (tracks[j]["last"] is not None and per.t[k] - tracks[j]["last_t"] <= _LINK_S,
                                             -sign * tracks[j]["vote"]))
            tr = tracks[i]
            tr["px"][k], tr["world"][k], tr["score"][k] = px, wd, score
            tr["vote"] += (1.0 if side == "right" else -1.0) * score
            tr["last"], tr["last_t"] = palm, per.t[k]
            free.remove(i)
    a, b = tracks
    # the track with the stronger vote takes its side; the other the opposite one
    if abs(a["vote"]) >= abs(b["vote"]):
        side_a = "right" if a["vote"] >= 0 else "left"
    else:
        side_a = "left" if b["vote"] >= 0 else "right"
    side_b = "left" if side_a == "right" else "right"
    return {side_a: HandTrack(side_a, a["px"], a["world"], a["score"], a["vote"]),
            side_b: HandTrack(side_b, b["px"], b["world"], b["score"], b["vote"])}
