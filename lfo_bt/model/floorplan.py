"""Floor-plan geometry: convex polygons (corners in order, [m]) and discs in the x-y plane.

Why one module: the kitchen's layout sampler keeps furniture, the robot's start and the cup
apart with these tests, and the stance keeps the walking robot's body out of furniture with
the same ones.  Pure NumPy, no robot or scene.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cross2", "disc_touches", "polygons_overlap"]


def cross2(a: np.ndarray, b: np.ndarray) -> float:
    """The z of the cross product of two floor-plan vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def polygons_overlap(a: np.ndarray, b: np.ndarray, gap: float = 0.0) -> bool:
    """Whether two convex polygons come closer than ``gap`` [m] (separating-axis test on
    their edge normals)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    for poly in (a, b):
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-e[1], e[0]]) / max(1e-12, float(np.hypot(*e)))
            pa, pb = a @ n, b @ n
            if pa.max() + gap <= pb.min() or pb.max() + gap <= pa.min():
                return False
    return True


def disc_touches(center: np.ndarray, radius: float, poly: np.ndarray) -> bool:
    """Whether a disc touches a convex polygon: its centre inside, or an edge nearer than
    ``radius`` [m].  Either winding."""
    c, poly = np.asarray(center, float)[:2], np.asarray(poly, float)
    n = len(poly)
    turns = [cross2(poly[(i + 1) % n] - poly[i], c - poly[i]) for i in range(n)]
    if all(t >= 0 for t in turns) or all(t <= 0 for t in turns):
        return True
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        t = float(np.clip((c - p) @ (q - p) / max(1e-12, float((q - p) @ (q - p))), 0.0, 1.0))
        if np.hypot(*(p + t * (q - p) - c)) < radius:
            return True
    return False
