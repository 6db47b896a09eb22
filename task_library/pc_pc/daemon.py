"""Encoder daemon of PC-PC (paper Sec. IV-C): a plane fit of the stroke; the trajectory in the plane; the force presses into it.
"""

from __future__ import annotations

import numpy as np

from lfo_bt.model.skills import PlaneSkill
from lfo_bt.skills.encoding import (
    EncoderContext,
    Segment,
    arc_resample,
    fit_plane,
    residual_score,
    unit,
    vec3,
)

PLANE_SPACING_M = 0.02  #: one trajectory point every this much of the stroke [m]


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> PlaneSkill:
    """Plane fit; the force presses into it (−normal, the normal facing up, the hand's side)."""
    p = segment.p
    pl = fit_plane(p)
    n = pl.normal if pl.normal[2] >= 0 else -pl.normal
    u = pl.axes[0]
    v = np.cross(n, u)
    origin = p[0] - float((p[0] - pl.centroid) @ n) * n
    rel = arc_resample(p, PLANE_SPACING_M) - origin
    traj = [(float(r @ u), float(r @ v)) for r in rel]
    return PlaneSkill(origin=vec3(origin), plane_axes=(vec3(u), vec3(v)), trajectory=traj, axis=vec3(unit(-n)))


def fit(segment: Segment, context: EncoderContext) -> float:
    """Out-of-plane RMS of the stroke, on the residual scale."""
    return residual_score(fit_plane(segment.p).rms)
