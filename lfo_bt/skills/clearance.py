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

**Beside, not only over** (:class:`Obstacle`, :func:`obstacles`, :func:`penetration`,
:func:`depths`, :func:`clearing_shift`, :func:`arm_points`): a model of what stands *beside* a
path at the height it runs — the solid under each area's floor (its footprint, from the ground
up to the floor) for the furniture carrying it, as the stance does, and every other known
object as its box (``ObjectInfo.size``) where it is seen now — and the least sideways shift
that keeps a path's parts clear, allowed as near as it starts.  Measured on the kitchen
variation, seeds 1–20: the back of the wiping hand, the wrist or the elbow met the shelf's side
with up to 93 N on seeds 1, 5, 7, 14 and 15.  **Not used by a behaviour yet**: tried on the
wipe's stroke (shift, mirror, narrow), it changed the person's stroke on 9 of 10 fixed-stand
seeds where that stroke succeeds, because these footprints and :data:`HAND_BOX_M` put the hand
2–3 cm into the shelf where the real hand passes; it needs a tighter model of the shelf (its
open front, its side boards) before a behaviour may act on it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.model.environment import EnvironmentModel

__all__ = ["CLEARANCE_M", "RAMP_SLOPE", "SIDE_CLEARANCE_M", "Obstacle", "clear_surfaces", "clearing_shift", "densify", "hand_parts",
           "obstacles", "penetration", "depths", "arm_points", "ARM_SPHERES"]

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
#: A cylinder's footprint as a square of its disc's area: half edge = radius × √π / 2
CYLINDER_HALF = math.sqrt(math.pi) / 2
#: [m] what stands beside a path is kept this far from the carried parts (sideways)
SIDE_CLEARANCE_M = 0.02
#: [m] an obstacle must rise this far above the surface the work is on to count (the surface
#: itself, and patches on it, are not beside the path)
ABOVE_SURFACE_M = 0.01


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


@dataclass(frozen=True)
class Obstacle:
    """An upright box that stands beside a path: a footprint (centre, half edges [m], ``yaw``
    [rad] about the world z) over a height range [m, world]."""

    name: str
    center_xy: tuple[float, float]
    half_xy: tuple[float, float]
    yaw: float
    z_lo: float
    z_hi: float

    def local_xy(self, p: Sequence[float]) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(p, float)[:2] - np.asarray(self.center_xy, float)
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])

    def axes(self) -> np.ndarray:
        """The footprint's own x and y axes in the world (rows)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, s], [-s, c]])

    def depth(self, p: Sequence[float], radius: float, margin: float) -> float:
        """How far the point ``p`` (a part of that ``radius`` [m]) is inside the footprint grown
        by ``radius`` + ``margin`` [m] at a height it covers: > 0 inside, ≤ 0 clear."""
        z = float(p[2])
        if z < self.z_lo - radius or z > self.z_hi + radius:
            return -math.inf
        q = np.abs(self.local_xy(p)) - (np.asarray(self.half_xy) + radius + margin)
        return float(-np.max(q))


def obstacles(env: EnvironmentModel, objects: Mapping[str, object] | None = None, exclude: Iterable[str] = (),
              surface_z: float | None = None) -> list[Obstacle]:
    """What may stand beside a path, from the environment model: the solid under every area
    (handles excepted) from the ground to its floor, and every known object with a size
    (``ObjectInfo.size``) where ``objects`` (name → pose with ``position`` and ``rotation``, the
    world as seen now) puts it; ``exclude``: names of areas and objects left out (the held
    object).  With ``surface_z`` [m], only what rises :data:`ABOVE_SURFACE_M` above it."""
    skip = set(exclude) | {a.handle_area for a in env.articulations}
    out = []
    for a in env.areas:
        if a.name in skip:
            continue
        floor = float(a.center[2] - a.size[2] / 2)
        out.append(Obstacle(a.name, (float(a.center[0]), float(a.center[1])), (float(a.size[0]) / 2, float(a.size[1]) / 2),
                            float(a.yaw), -math.inf, floor))
    for o in env.objects:
        if o.name in skip or o.size is None or objects is None or o.name not in objects:
            continue
        pose = objects[o.name]
        p = np.asarray(pose.position, float)
        R = np.asarray(pose.rotation, float)
        yaw = math.atan2(R[1, 0], R[0, 0])
        h = float(o.size[2]) / 2
        half = (float(o.size[0]) / 2, float(o.size[1]) / 2)
        if o.attributes.get("shape") == "cylinder":  # the square of the disc's area, not its bounding square (41 % out at the corners)
            half = (half[0] * CYLINDER_HALF, half[1] * CYLINDER_HALF)
        out.append(Obstacle(o.name, (float(p[0]), float(p[1])), half, yaw, float(p[2]) - h, float(p[2]) + h))
    if surface_z is not None:
        out = [b for b in out if b.z_hi > surface_z + ABOVE_SURFACE_M]
    return out


def penetration(points: np.ndarray, radii: Sequence[float], obs: Sequence[Obstacle], margin: float = SIDE_CLEARANCE_M,
                allow: Mapping[str, float] | None = None) -> tuple[float, str | None]:
    """The deepest any of ``points`` (N × 3 [m, world], each of its radius) reaches into an
    obstacle grown by ``margin``, beyond that obstacle's ``allow`` [m] (how deep the parts
    already are where the motion starts: a path may stay as near as it starts, not come
    nearer), and that obstacle's name (≤ 0, None: all clear)."""
    allow = allow or {}
    worst, name = 0.0, None
    for b in obs:
        a = max(0.0, float(allow.get(b.name, 0.0)))
        for p, r in zip(points, radii):
            d = b.depth(p, float(r), margin) - a
            if d > 1e-6 and d > worst:
                worst, name = d, b.name
    return worst, name


def depths(points: np.ndarray, radii: Sequence[float], obs: Sequence[Obstacle], margin: float = SIDE_CLEARANCE_M) -> dict[str, float]:
    """Per obstacle, the deepest any of ``points`` reaches into it grown by ``margin`` [m] (>
    0 only): what :func:`penetration` is told to ``allow`` where a motion starts."""
    out = {}
    for b in obs:
        d = max((b.depth(p, float(r), margin) for p, r in zip(points, radii)), default=-math.inf)
        if d > 0:
            out[b.name] = d
    return out


def clearing_shift(points: np.ndarray, radii: Sequence[float], obs: Sequence[Obstacle], margin: float = SIDE_CLEARANCE_M,
                   max_shift_m: float = 0.10, rounds: int = 8, allow: Mapping[str, float] | None = None) -> np.ndarray | None:
    """The shortest horizontal shift [m, world xy] found that moves every one of ``points`` (a
    path's carried parts, each of its radius) ``margin`` clear of every obstacle beside it:
    each round takes the deepest obstacle and moves all the points out of it along whichever
    of its four sides needs the least (``allow``: as :func:`penetration`).  None when no shift
    within ``max_shift_m`` clears them."""
    allow = allow or {}
    P = np.asarray(points, float)
    r = np.asarray(radii, float)
    shift = np.zeros(2)
    for _ in range(rounds):
        Q = P.copy()
        Q[:, :2] += shift
        depth, name = penetration(Q, r, obs, margin, allow)
        if name is None:
            return shift
        b = next(o for o in obs if o.name == name)
        a = max(0.0, float(allow.get(name, 0.0)))
        best = None
        for k, axis in enumerate(b.axes()):
            for sign in (1.0, -1.0):
                need = 0.0
                for p, rad in zip(Q, r):
                    if b.depth(p, float(rad), margin) <= a:
                        continue
                    q = b.local_xy(p)
                    half = b.half_xy[k] + rad + margin - a
                    need = max(need, half - sign * q[k] + 1e-4)
                if best is None or need < best[0]:
                    best = (need, sign * axis)
        shift = shift + best[0] * best[1]
        if float(np.linalg.norm(shift)) > max_shift_m:
            return None
    Q = P.copy()
    Q[:, :2] += shift
    return shift if penetration(Q, r, obs, margin, allow)[1] is None else None


#: Spheres standing for the forearm's links (link, centre in the link frame [m], radius [m]),
#: from robots/g1/collision.py's contact shapes: what of the arm, besides the hand, passes
#: beside furniture (the elbow met the shelf while the hand wiped beside it: 90 N).
ARM_SPHERES: tuple[tuple[str, tuple[float, float, float], float], ...] = (
    ("elbow_link", (0.003, 0.0, 0.0), 0.034),
    ("elbow_link", (0.067, 0.0, 0.0), 0.034),
    ("wrist_roll_link", (0.028, 0.0, 0.0), 0.032),
    ("wrist_pitch_link", (0.023, 0.0, 0.0), 0.03),
)


def arm_points(kin, Q: np.ndarray, names: Sequence[str], side: str, every: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Where the ``side`` forearm's spheres (:data:`ARM_SPHERES`) pass along the joint path
    ``Q`` (rows ordered as ``names``), every ``every``-th row and the last: (N × 3 centres [m,
    world], N radii [m]).  ``kin``: the robot's kinematics (:class:`lfo_bt.motion.kinematics`);
    its configuration is left at ``Q``'s last row."""
    rows = list(range(0, len(Q), max(1, every)))
    if rows[-1] != len(Q) - 1:
        rows.append(len(Q) - 1)
    P, r = [], []
    for i in rows:
        kin.set_q(Q[i], names=names)
        for link, c, rad in ARM_SPHERES:
            T = kin.T_world_frame(f"{side}_{link}")
            P.append(T[:3, :3] @ np.asarray(c, float) + T[:3, 3])
            r.append(rad)
    return np.asarray(P).reshape(-1, 3), np.asarray(r)
