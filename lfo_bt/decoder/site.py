"""On site: a task model's coordinates moved onto the furniture as it stands in this reset.

Why: a task model's ``world`` coordinates are those of its scene's *nominal* layout — the
synthetic person demonstrates in it, the video binding fits the person's motion to it, the
examples are written in it.  A real kitchen is never where it was taught: a reset (or a real
robot's perception) places the table, the shelf, the cabinet and the fridge elsewhere and
turned.  A wipe shown on the table must be made on the table; a carry ends over the shelf;
a door turns about its own hinge.  So before the tree is built, every operation's points and
directions move rigidly with the furniture it acts on — the area its object is released in,
or for a door or drawer its handle's area — from where that area stands in the nominal
layout to where it stands now (a planar motion: a shift and a turn about the vertical).

Which fields move, by their names in the skill models (:mod:`lfo_bt.model.skills`), for
built-in and plugin tasks alike: points ``origin``, ``center``, ``waypoints``; directions
``axis``, ``hinge_axis``, ``plane_axes``, ``direction``.  Plane coordinates
(``trajectory``), lengths, angles and forces do not change.  Skills in another ``frame``
than ``world`` are left alone.  ``notes["site"]`` in the report says, per operation, which
area carried it and how far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from lfo_bt.model.environment import EnvironmentModel

__all__ = ["SiteMotion", "operation_anchor", "on_site"]

POINT_FIELDS = ("origin", "center", "waypoints")
DIRECTION_FIELDS = ("axis", "hinge_axis", "plane_axes", "direction")
#: Motions smaller than this are not applied (the nominal layout itself) [m, rad].
NEGLIGIBLE_M = 1e-6
NEGLIGIBLE_RAD = 1e-6


@dataclass(frozen=True)
class SiteMotion:
    """The planar rigid motion of one area from the nominal layout to this reset."""

    area: str
    yaw: float  #: turn about the vertical [rad]
    c0: np.ndarray  #: the area's nominal centre [m, world]
    c1: np.ndarray  #: its centre now [m, world]

    @staticmethod
    def between(name: str, nominal: EnvironmentModel, site: EnvironmentModel) -> "SiteMotion | None":
        a0 = next((a for a in nominal.areas if a.name == name), None)
        a1 = next((a for a in site.areas if a.name == name), None)
        if a0 is None or a1 is None:
            return None
        return SiteMotion(name, float(a1.yaw) - float(a0.yaw), np.asarray(a0.center, float), np.asarray(a1.center, float))

    def _R(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def point(self, p) -> np.ndarray:
        return self._R() @ (np.asarray(p, float) - self.c0) + self.c1

    def direction(self, v) -> np.ndarray:
        return self._R() @ np.asarray(v, float)

    @property
    def negligible(self) -> bool:
        return bool(np.linalg.norm(self.c1 - self.c0) < NEGLIGIBLE_M and abs(self.yaw) < NEGLIGIBLE_RAD)

    def as_dict(self, operation: int) -> dict[str, Any]:
        d = self.c1 - self.c0
        return {"operation": operation, "area": self.area, "moved_m": [round(float(d[0]), 4), round(float(d[1]), 4)],
                "turned_deg": round(math.degrees(self.yaw), 2)}


def operation_anchor(op: Any, env: EnvironmentModel) -> str | None:
    """The area an operation's coordinates belong to: a held articulation's handle area, else
    the last release's location, else the grasp's location."""
    grasp = next((t for t in op.tasks if t.type == "grasp"), None)
    if grasp is not None:
        art = next((a for a in env.articulations if a.name == getattr(grasp.skill, "object", None)), None)
        if art is not None:
            return art.handle_area
    release = next((t for t in reversed(op.tasks) if t.type == "release"), None)
    for t in (release, grasp):
        loc = getattr(getattr(t, "skill", None), "location", None) if t is not None else None
        if loc:
            return loc
    return None


def _moved(value: Any, fn) -> Any:
    """``fn`` applied to a 3-vector, or to each row of a list/tuple of them (the container kept)."""
    arr = np.asarray(value, float)
    if arr.ndim == 1:
        return tuple(float(x) for x in fn(arr))
    rows = [tuple(float(x) for x in fn(row)) for row in arr]
    return tuple(rows) if isinstance(value, tuple) else rows


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def on_site(doc: Any, site: EnvironmentModel, nominal: EnvironmentModel | None) -> tuple[Any, list[dict[str, Any]], dict[int, SiteMotion]]:
    """``doc`` with each operation's world coordinates moved with its anchor area from the
    ``nominal`` layout to ``site`` (a copy; ``doc`` is not changed), what moved (report notes),
    and the motion per operation index.  Without a nominal environment (a scene that cannot
    say) the model is used as written."""
    if nominal is None:
        return doc, [], {}
    notes: list[dict[str, Any]] = []
    motions: dict[int, SiteMotion] = {}
    ops = []
    for i, op in enumerate(doc.operations):
        name = operation_anchor(op, site)
        motion = SiteMotion.between(name, nominal, site) if name else None
        if motion is None or motion.negligible:
            ops.append(op)
            continue
        tasks = []
        for t in op.tasks:
            sk = t.skill
            if getattr(sk, "frame", "world") != "world":
                tasks.append(t)
                continue
            upd: dict[str, Any] = {}
            for f in POINT_FIELDS:
                if getattr(sk, f, None) is not None:
                    upd[f] = _moved(getattr(sk, f), motion.point)
            for f in DIRECTION_FIELDS:
                if getattr(sk, f, None) is not None:
                    upd[f] = _moved(getattr(sk, f), lambda v: _unit(motion.direction(v)))
            tasks.append(t.model_copy(update={"skill": sk.model_copy(update=upd)}) if upd else t)
        ops.append(op.model_copy(update={"tasks": tasks}))
        notes.append(motion.as_dict(i))
        motions[i] = motion
    return doc.model_copy(update={"operations": ops}), notes, motions
