"""Small signal tools shared by the video modules: gap-aware smoothing and runs."""

from __future__ import annotations

import numpy as np

__all__ = ["runs", "fill_gaps", "smooth", "median_filter"]


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive [start, stop] runs where ``mask`` holds."""
    d = np.diff(np.concatenate([[0], np.asarray(mask, np.int8), [0]]))
    return [(int(a), int(b) - 1) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1))]


def fill_gaps(t: np.ndarray, x: np.ndarray, max_gap_s: float | None = None) -> np.ndarray:
    """Linear interpolation over NaN runs (held at the ends); runs longer than ``max_gap_s``
    stay NaN.  Works on (N,) or (N, D)."""
    x = np.array(x, float)
    flat = x.reshape(len(x), -1)
    for j in range(flat.shape[1]):
        col = flat[:, j]
        ok = np.isfinite(col)
        if ok.sum() == 0:
            continue
        filled = np.interp(t, t[ok], col[ok])
        if max_gap_s is not None:
            for a, b in runs(~ok):
                lo, hi = max(a - 1, 0), min(b + 1, len(t) - 1)
                if t[hi] - t[lo] > max_gap_s or a == 0 or b == len(t) - 1:
                    filled[a:b + 1] = np.nan
        flat[:, j] = filled
    return flat.reshape(x.shape)


def median_filter(x: np.ndarray, half: int) -> np.ndarray:
    """Running median over ±``half`` samples, ignoring NaN (NaN stays NaN)."""
    x = np.asarray(x, float)
    out = np.full_like(x, np.nan)
    for i in range(len(x)):
        if not np.all(np.isfinite(np.atleast_1d(x[i]))):
            continue
        w = x[max(0, i - half):i + half + 1]
        out[i] = np.nanmedian(w, axis=0)
    return out


def smooth(x: np.ndarray, half: int) -> np.ndarray:
    """Running mean over ±``half`` samples, ignoring NaN (NaN stays NaN)."""
    x = np.asarray(x, float)
    out = np.full_like(x, np.nan)
    for i in range(len(x)):
        if not np.all(np.isfinite(np.atleast_1d(x[i]))):
            continue
        out[i] = np.nanmean(x[max(0, i - half):i + half + 1], axis=0)
    return out
