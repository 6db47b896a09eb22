"""Geometric fits of a hand trajectory (paper Sec. IV-C-1): plane, line, circle, waypoints.

Pure functions on (N, 3) point arrays [m]; each returns its parameters and the RMS
residual [m], which the task daemons turn into ``fit`` scores to tell a slide from a swing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

__all__ = ["PlaneFit", "LineFit", "CircleFit", "fit_plane", "fit_line", "fit_circle", "arc_resample", "unit"]


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` normalized; a zero vector is an error the caller must not hide."""
    v = np.asarray(v, float)
    n = float(np.linalg.norm(v))
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError("zero-length direction")
    return v / n


@dataclass(frozen=True)
class PlaneFit:
    centroid: np.ndarray  #: [m]
    normal: np.ndarray  #: unit
    axes: tuple[np.ndarray, np.ndarray]  #: in-plane unit axes, (u: largest spread, v = normal × u)
    rms: float  #: out-of-plane residual [m]


@dataclass(frozen=True)
class LineFit:
    point: np.ndarray  #: centroid [m]
    direction: np.ndarray  #: unit, oriented from the first point toward the last
    rms: float  #: distance of points from the line [m]


@dataclass(frozen=True)
class CircleFit:
    center: np.ndarray  #: [m], in the fitted plane
    normal: np.ndarray  #: unit plane normal, oriented so the points sweep a positive angle
    radius: float  #: [m]
    angle: float  #: swept angle first → last point about ``normal`` [rad], ≥ 0
    rms: float  #: radial residual and out-of-plane residual, combined [m]


def fit_plane(p: np.ndarray) -> PlaneFit:
    """Least-squares plane (SVD of the centred points)."""
    c = p.mean(axis=0)
    _, s, vt = np.linalg.svd(p - c, full_matrices=False)
    n = vt[2]
    u = vt[0]
    v = np.cross(n, u)
    return PlaneFit(c, n, (u, v), float(s[2] / math.sqrt(len(p))))


def fit_line(p: np.ndarray) -> LineFit:
    """Least-squares 3-D line through the centroid along the principal direction."""
    c = p.mean(axis=0)
    _, s, vt = np.linalg.svd(p - c, full_matrices=False)
    d = vt[0]
    if float((p[-1] - p[0]) @ d) < 0:
        d = -d
    resid = float(math.sqrt((s[1] ** 2 + s[2] ** 2) / len(p)))
    return LineFit(c, d, resid)


def fit_circle(p: np.ndarray) -> CircleFit:
    """Circle in 3-D: plane by SVD, then an algebraic (Kåsa) fit refined geometrically.

    The geometric refinement removes the Kåsa fit's bias toward small circles on short,
    noisy arcs, which matters for a door swung through 60° with a jittery tracker.
    """
    pl = fit_plane(p)
    u, v = pl.axes
    q = np.column_stack([(p - pl.centroid) @ u, (p - pl.centroid) @ v])
    A = np.column_stack([q, np.ones(len(q))])
    b = -(q ** 2).sum(axis=1)
    (D, E, F), *_ = np.linalg.lstsq(A, b, rcond=None)
    c0 = np.array([-D / 2, -E / 2])
    r0 = math.sqrt(max(float(c0 @ c0 - F), 1e-12))

    def resid(x: np.ndarray) -> np.ndarray:
        return np.linalg.norm(q - x[:2], axis=1) - x[2]

    sol = least_squares(resid, np.array([c0[0], c0[1], r0]), method="lm", max_nfev=200)
    cx, cy, r = sol.x
    r = abs(float(r))
    center = pl.centroid + cx * u + cy * v
    n = pl.normal
    a, b_ = p[0] - center, p[-1] - center
    # accumulate the swept angle along the path (robust past 180°)
    rel = q - np.array([cx, cy])
    ang = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    sweep = float(ang[-1] - ang[0])
    if sweep < 0:
        n, sweep = -n, -sweep
    del a, b_
    rms = float(math.sqrt(np.mean(resid(sol.x) ** 2) + pl.rms ** 2))
    return CircleFit(center, n, r, sweep, rms)


def arc_resample(p: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ``spacing`` [m] of arc length along a path, both ends included (≥ 2)."""
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, int(math.ceil(s[-1] / spacing)) + 1)
    q = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(q, s, p[:, k]) for k in range(3)], axis=1)
