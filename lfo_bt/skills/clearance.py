"""A held object's path lifted clear of the surfaces it passes over.

Why: a carry's waypoints are the person's hand path, fitted (or re-anchored) to where the
object and its destination stand now.  Their heights cleared the person's furniture; they do
not clear this kitchen's when the object started nearer the shelf than the person's did, or
the shelf stands elsewhere — the cup's side then meets the shelf's edge and the carry stalls
against it (measured: the cup stuck 24 cm short, tilted 21°).  So every point of the path
keeps the object's bottom :data:`CLEARANCE_M` above each surface whose footprint (grown by the
object's half width and the clearance) lies under it, and the path rises toward such a
surface no steeper than :data:`RAMP_SLOPE` (height per horizontal distance), so the straight
segments between samples clear its edge too.  Heights only ever go up.  Surfaces are the
environment model's areas (each lies on one), handles excepted.

Only what lies *under* a path is modelled.  A model of what stands *beside* it (furniture
sides, other objects) was tried on branch ``kitchen8`` for the wipe's stroke and not kept: the
areas' footprints put the hand 2–3 cm into the shelf where the real hand passes (the shelf's
open front and side boards are not in the environment model), so it changed the person's
stroke on 9 of 10 fixed-stand seeds where that stroke succeeds (docs/randomization.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lfo_bt.model.environment import EnvironmentModel

__all__ = ["CLEARANCE_M", "RAMP_SLOPE", "clear_surfaces", "densify", "hand_parts"]

CLEARANCE_M = 0.03  #: [m] the object's bottom above a surface it passes over
RAMP_SLOPE = 1.0  #: [m/m] steepest rise toward a surface ahead (45°)
DENSE_STEP_M = 0.01  #: [m] the path is judged at this spacing
MIN_SPACING_M = 1e-3  #: [m] nearer samples of the raised path are one
#: A closed Dex3 hand's extent in its palm frame [m]: x along the fingers (palm to the
#: curled fingertips), y along the palm normal (the back of the hand, −, to the fingers,
#: +: mirrored for a hand whose normal is −y), z the spread axis (robots/g1/collision.py's
#: palm box, ±4.4 cm along the spread axis, and finger capsules).
HAND_BOX_M = ((0.0, 0.10), (-0.02, 0.05), (-0.044, 0.044))
#: The wrist yaw link, rigid with the palm, in the palm frame [m] (robots/g1/collision.py:
#: its box, 4.2 cm behind the palm origin).  Why: on the kitchen variation the cup's carry
#: began with the wrist, not the hand, under the shelf's edge (175 N, the carry stalled 26 cm
#: short): a hand box without it cleared the shelf on paper.  (That seed still fails: the wrist
#: is at the shelf from the grasp on, and lifting over it does not free it.)
WRIST_BOX_M = ((-0.06, 0.0), (-0.027, 0.027), (-0.03, 0.03))

def densify(W: np.ndarray, step: float = DENSE_STEP_M) -> np.ndarray:
    """``W`` (N × 3) with points inserted so no two neighbours are more than ``step`` apart
    (repeated points dropped)."""
    out = [W[0]]
    for a, b in zip(W[:-1], W[1:]):
        if float(np.linalg.norm(b - a)) < 1e-9:
            continue
        n = max(1, int(np.ceil(float(np.linalg.norm(b - a)) / step)))
        out += [a + (b - a) * k / n for k in range(1, n + 1)]
    return np.asarray(out)


def clear_surfaces(W: Sequence[Sequence[float]], env: EnvironmentModel, parts: Sequence[tuple[Sequence[float], float]],
                   keep_first: bool = True) -> tuple[np.ndarray, float]:
    """The path ``W`` [m, world] of a held object's reference point, raised where needed so
    that every carried part clears the surfaces under it.  ``parts``: (offset from the
    reference point [m, world], footprint radius [m]) — the object's bottom and the hand's
    corners, which travel with it.  Returns (the densified, raised path, the largest raise
    [m]).  ``keep_first``: the first point (where the object is now) stays."""
    P = densify(np.asarray(W, float))
    handles = {a.handle_area for a in env.articulations}
    need = np.full(len(P), -np.inf)
    for a in env.areas:
        if a.name in handles:
            continue
        floor = float(a.center[2] - a.size[2] / 2)
        for offset, radius in parts:
            d = np.asarray(offset, float)
            half = np.asarray(a.size[:2], float) / 2 + radius + CLEARANCE_M
            for i, p in enumerate(P):
                q = a.local(p + d)
                if abs(q[0]) <= half[0] and abs(q[1]) <= half[1]:
                    need[i] = max(need[i], floor + CLEARANCE_M - d[2])
    # rise toward a surface ahead (and stay up after one) no steeper than the ramp
    xy = P[:, :2]
    ramp = need.copy()
    for j in np.nonzero(np.isfinite(need))[0]:
        d = np.linalg.norm(xy - xy[j], axis=1)
        ramp = np.maximum(ramp, need[j] - RAMP_SLOPE * d)
    out = P.copy()
    lo = 1 if keep_first else 0
    out[lo:, 2] = np.maximum(P[lo:, 2], ramp[lo:])
    raised = float(np.max(out[:, 2] - P[:, 2])) if len(P) else 0.0
    # raising a climb flattens its samples onto one height: drop the repeats (a path that
    # stands still between two samples cannot be timed)
    keep = [0] + [i for i in range(1, len(out)) if np.linalg.norm(out[i] - out[i - 1]) > MIN_SPACING_M]
    return out[keep], raised


def hand_parts(T_world_palm: np.ndarray, p_ref: Sequence[float], normal_sign: float = 1.0, wrist: bool = True) -> list[tuple[np.ndarray, float]]:
    """The corners of a closed hand's box in the palm frame (:data:`HAND_BOX_M`) and, with
    ``wrist``, of the wrist's (:data:`WRIST_BOX_M`), as offsets from the held object's
    reference point ``p_ref`` [m, world], each a point (radius 0).
    ``normal_sign``: the sign of the palm normal's y in the palm frame (the left Dex3's is −)."""
    R, p = np.asarray(T_world_palm, float)[:3, :3], np.asarray(T_world_palm, float)[:3, 3]
    out = []
    for k, ((x0, x1), (y0, y1), (z0, z1)) in enumerate((HAND_BOX_M, WRIST_BOX_M) if wrist else (HAND_BOX_M,)):
        if normal_sign < 0 and k == 0:
            y0, y1 = -y1, -y0
        out += [(R @ np.array([x, y, z]) + p - np.asarray(p_ref, float), 0.0) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    return out

