"""The demonstrated posture along a planned path: time-mapped, digitization steps smoothed on the sphere.

Why: a task model keeps the person's arm as 26-direction codes per frame (paper Sec. III-B).
Followed code by code, a path's posture target would jump 45° wherever the digitization
switches code, and the IK would leap between arm branches there (measured on the carry:
elbow jumps of 0.8 rad).  Here the path's ``n`` samples are mapped proportionally onto the
demonstrated segment (sample ``i`` ↔ demonstration time ``t_start + s_i (t_end - t_start)``)
and, at each, the code directions within ±``half_window_s`` of that instant are averaged and
normalized: between two neighbouring codes that is a point on the great circle joining
them, so a code switch becomes a smooth turn of the target over the window (a spherical
interpolation of the digitization step), and a constant code stays exactly that code's
direction.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np

from lfo_bt.model.posture import PostureSequence, direction_vector
from lfo_bt.motion.ik_targets import PostureTarget

__all__ = ["SMOOTH_HALF_WINDOW_S", "posture_directions", "posture_path"]

#: [s, demonstration time] half-width of the average that turns a code switch into a smooth turn
#: (a person's arm turns 45° in about this long at the speeds the demonstrations show)
SMOOTH_HALF_WINDOW_S = 0.3
_WINDOW_SAMPLES = 13  #: samples of the average across the window
_MIN_NORM = 0.2  #: an average shorter than this (codes nearly opposite) is replaced by the code at the instant


def _code_vectors(posture: PostureSequence, segment: str, pole_offset_deg: float) -> tuple[list[float], np.ndarray]:
    times = [f.t for f in posture.frames]
    vecs = np.array([direction_vector(f.code(segment), pole_offset_deg) for f in posture.frames])
    return times, vecs


def _at(times: list[float], vecs: np.ndarray, t: float) -> np.ndarray:
    """The code direction in effect at ``t`` (the last frame at or before it; the first before the start)."""
    k = bisect.bisect_right(times, t + 1e-9) - 1
    return vecs[max(k, 0)]


def posture_directions(posture: PostureSequence, segment: str, t: Sequence[float], half_window_s: float = SMOOTH_HALF_WINDOW_S,
                       pole_offset_deg: float = 5.0) -> np.ndarray:
    """Unit directions (len(t) × 3, body frame) of ``segment`` (e.g. ``"right_forearm"``) at the
    demonstration times ``t`` [s], each the normalized mean of the code directions within
    ±``half_window_s`` of it."""
    times, vecs = _code_vectors(posture, segment, pole_offset_deg)
    offsets = np.linspace(-half_window_s, half_window_s, _WINDOW_SAMPLES) if half_window_s > 0 else np.zeros(1)
    out = np.empty((len(t), 3))
    for i, ti in enumerate(t):
        m = np.sum([_at(times, vecs, float(ti) + o) for o in offsets], axis=0)
        n = float(np.linalg.norm(m))
        out[i] = m / n if n > _MIN_NORM * len(offsets) else _at(times, vecs, float(ti))
    return out


def _ramp(start: np.ndarray, dirs: np.ndarray, rate_rad: float) -> np.ndarray:
    """``dirs`` entered gradually from ``start``: sample ``i``'s target is at most
    ``(i + 1) × rate_rad`` [rad] from ``start`` toward it, on the great circle between them
    (the rest of the path unchanged)."""
    out = dirs.copy()
    s = start / np.linalg.norm(start)
    for i, d in enumerate(dirs):
        ang = float(np.arccos(np.clip(s @ d, -1.0, 1.0)))
        if ang <= (i + 1) * rate_rad or ang < 1e-9:
            continue
        a = (i + 1) * rate_rad / ang  # share of the way from start to d, along the great circle (slerp)
        if ang > np.pi - 1e-6:  # opposite: no unique circle; the demonstrated direction
            continue
        v = (np.sin((1.0 - a) * ang) * s + np.sin(a * ang) * d) / np.sin(ang)
        out[i] = v / np.linalg.norm(v)
    return out


#: [rad per path sample] how fast a path's posture target may turn away from the arm's shape at
#: its start: a task whose demonstrated posture differs from the shape the previous task left
#: re-shapes the arm gradually, not in the first waypoint (measured on the door: a 0.52 rad
#: shoulder step at the arc's first 1 cm)
RAMP_RAD_PER_SAMPLE = 0.05


def posture_path(posture: PostureSequence | None, side: str, t_start: float | None, t_end: float | None, n: int, weight: float,
                 share: tuple[float, float] = (0.0, 1.0), half_window_s: float = SMOOTH_HALF_WINDOW_S,
                 pole_offset_deg: float = 5.0, start: tuple[np.ndarray, np.ndarray] | None = None,
                 ramp_rad_per_sample: float = RAMP_RAD_PER_SAMPLE) -> list[list[PostureTarget]]:
    """One posture target per path sample (``n`` of them) for the robot's ``side`` arm: the
    demonstrated directions at the proportionally mapped time, smoothed (module docstring).

    ``share`` (s0, s1): the part of the demonstrated segment the path covers (0..1; e.g.
    (0.9, 1.0) for the last tenth).  Sample ``i`` maps to ``s0 + (i + 1) / n (s1 - s0)``: a
    path's samples are the poses *after* its start.  ``t_start``/``t_end`` default to the
    sequence's first and last frame.  ``start`` (upper arm, forearm; body frame): the arm's
    directions where the path starts — the targets then turn from them toward the
    demonstrated ones by at most ``ramp_rad_per_sample`` per sample.  Empty without a posture,
    without samples, or at weight 0 (a run without posture target plans exactly as if none had
    been demonstrated)."""
    if posture is None or not posture.frames or n <= 0 or weight <= 0:
        return []
    d0 = posture.frames[0].t if t_start is None else float(t_start)
    d1 = posture.frames[-1].t if t_end is None else float(t_end)
    s0, s1 = share
    s = s0 + (np.arange(1, n + 1) / n) * (s1 - s0)
    t = d0 + s * (d1 - d0)
    up = posture_directions(posture, f"{side}_upper_arm", t, half_window_s, pole_offset_deg)
    fo = posture_directions(posture, f"{side}_forearm", t, half_window_s, pole_offset_deg)
    if start is not None:
        up, fo = _ramp(np.asarray(start[0], float), up, ramp_rad_per_sample), _ramp(np.asarray(start[1], float), fo, ramp_rad_per_sample)
    return [[PostureTarget(side, tuple(u), tuple(f), weight=weight)] for u, f in zip(up, fo)]
