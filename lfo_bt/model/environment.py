"""The environment model: what a scene *means*, apart from how it is simulated.

The encoder labels grasp and release locations with the names of semantic areas
(``table-top``, ``shelf-top``, …), and the decoder computes grasp and release positions
inside those areas on site (paper Sec. IV-C-3, Table II).  Both need the same names, so
they live here, in one JSON file per scene (``scenes/<scene>/environment.json``).

Units: metres, radians; positions and box centres in the world frame; quaternions
``[w, x, y, z]``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfo_bt.model.bounds import SCENE_MARGIN_M, Number

__all__ = ["Area", "ObjectInfo", "Articulation", "RobotMount", "EnvironmentModel"]

Vec3 = tuple[Number, Number, Number]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Area(_Strict):
    """A semantic area: a box in the world frame, upright, turned ``yaw`` about the world z.

    Furniture in a real kitchen does not stand square to the robot, so neither do its areas:
    the box's own x edge points along (cos yaw, sin yaw, 0).  ``yaw`` 0 is an axis-aligned box.
    """

    name: str
    center: Vec3 = Field(description="box centre [m, world]")
    size: Vec3 = Field(description="full edge lengths [m], along the box's own axes")
    yaw: Number = Field(default=0.0, description="the box's turn about the world z [rad]")

    def rotation(self) -> np.ndarray:
        """3×3 rotation from the box's frame to the world."""
        c, s = np.cos(float(self.yaw)), np.sin(float(self.yaw))
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def local(self, p: np.ndarray | Vec3) -> np.ndarray:
        """``p`` [m, world] in the box's frame (origin at its centre)."""
        return self.rotation().T @ (np.asarray(p, float) - np.asarray(self.center, float))

    def to_world(self, q: np.ndarray | Vec3) -> np.ndarray:
        """A point ``q`` of the box's frame [m] in the world."""
        return np.asarray(self.center, float) + self.rotation() @ np.asarray(q, float)

    def footprint(self) -> np.ndarray:
        """The box's 4 floor-plan corners [m, world], in order (4 × 2)."""
        sx, sy = self.size[0] / 2, self.size[1] / 2
        return np.array([self.to_world((x, y, 0.0))[:2] for x, y in ((-sx, -sy), (sx, -sy), (sx, sy), (-sx, sy))])

    def contains(self, p: np.ndarray | Vec3, margin: float = 0.0) -> bool:
        """Whether point ``p`` [m, world] lies inside the box grown by ``margin`` [m]."""
        d = np.abs(self.local(p))
        return bool(np.all(d <= np.asarray(self.size) / 2 + margin))


class ObjectInfo(_Strict):
    """A free object the robot can grasp, with the attributes a demonstrator may say."""

    name: str
    attributes: dict[str, str] = Field(default_factory=dict, description="e.g. {'color': 'red'}")
    area: str = Field(description="the area it starts in")
    body: str = Field(description="MuJoCo body name")
    position: Vec3 | None = Field(
        default=None, description="where it starts in this reset [m, world], when the scene knows (a demonstrator reads it)")
    size: Vec3 | None = Field(
        default=None, description="its bounding box's full edges in its own frame, resting upright [m]: the object model a "
                                  "tracker fits (under perception noise a grasp tells a flat object from a tall one by it)")


class Articulation(_Strict):
    """A jointed part of the furniture (fridge door, drawer) with its handle."""

    name: str
    kind: Literal["revolute", "prismatic"]
    joint: str = Field(description="MuJoCo joint name")
    handle_area: str
    axis: Vec3 = Field(description="joint axis, unit [world]")
    anchor: Vec3 = Field(description="a point on the joint axis [m, world] (revolute)")
    range: tuple[Number, Number] = Field(description="closed stop, open stop [rad or m]")
    body: str | None = Field(default=None, description="the moving MuJoCo body (default: the name with '-' as '_')")


class RobotMount(_Strict):
    """Where the robot's pelvis is fixed in the world."""

    base_position: Vec3 = Field(description="pelvis origin [m, world]")
    base_quaternion: tuple[Number, Number, Number, Number] = Field(default=(1.0, 0.0, 0.0, 0.0), description="[w, x, y, z]")


class EnvironmentModel(_Strict):
    """Semantic areas, objects, articulations and the robot mount of one scene."""

    scene: str
    robot: RobotMount
    areas: list[Area] = Field(min_length=1, description="at least one: grasp and release locations name areas")
    objects: list[ObjectInfo] = Field(default_factory=list)
    articulations: list[Articulation] = Field(default_factory=list)

    def area(self, name: str) -> Area:
        for a in self.areas:
            if a.name == name:
                return a
        raise KeyError(f"no area {name!r} in scene {self.scene!r}; areas: {', '.join(a.name for a in self.areas)}")

    def object(self, name: str) -> ObjectInfo:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(f"no object {name!r} in scene {self.scene!r}; objects: {', '.join(o.name for o in self.objects)}")

    def articulation(self, name: str) -> Articulation:
        for a in self.articulations:
            if a.name == name:
                return a
        raise KeyError(f"no articulation {name!r} in scene {self.scene!r}")

    def workspace(self, margin: float = SCENE_MARGIN_M) -> tuple[np.ndarray, np.ndarray]:
        """The box [m, world] a position must lie in to belong to this scene: every area and
        the robot mount, grown by ``margin`` (see :data:`lfo_bt.model.bounds.SCENE_MARGIN_M`)."""
        c = np.array([a.center for a in self.areas], float)
        h = np.array([np.abs(a.rotation()) @ (np.asarray(a.size, float) / 2) for a in self.areas])  # world-axis half extents
        lo = np.minimum((c - h).min(axis=0), self.robot.base_position)
        hi = np.maximum((c + h).max(axis=0), self.robot.base_position)
        return lo - margin, hi + margin

    def outside(self, p: np.ndarray | Vec3, margin: float = SCENE_MARGIN_M) -> float:
        """How far ``p`` [m, world] lies outside :meth:`workspace` (0 inside) [m]."""
        lo, hi = self.workspace(margin)
        q = np.asarray(p, float)
        return float(np.linalg.norm(np.maximum(lo - q, 0) + np.maximum(q - hi, 0)))

    def area_at(self, p: np.ndarray | Vec3, margin: float = 0.05) -> str | None:
        """Name of the area containing ``p`` (the smallest one if several do), else the
        nearest within ``margin`` [m] — how a grasp or release location is labelled."""
        inside = [a for a in self.areas if a.contains(p)]
        if inside:
            return min(inside, key=lambda a: float(np.prod(a.size))).name
        near = [a for a in self.areas if a.contains(p, margin)]
        if near:
            return min(near, key=lambda a: float(np.linalg.norm(np.asarray(p) - np.asarray(a.center)))).name
        return None
