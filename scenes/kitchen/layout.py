"""Where the kitchen's furniture stands, and what its places are called.

One source of truth for geometry: the MJCF builder (:mod:`scenes.kitchen.furniture`) and
the environment model (``environment.json``: named areas, articulations, robot mount) are
both derived from :class:`KitchenLayout`, so a randomized furniture offset moves the
semantic areas with the furniture.  ``environment.json`` is the nominal layout written out
(``python -m scenes.kitchen.layout`` regenerates it; a test checks the two agree).

Why this arrangement (robot pelvis fixed at (0, 0, 0.793), facing +x):

* The Dex3 hand reaches about 0.45 m from the shoulder with a stiff waist.  A 0.38 m fridge
  door hinged on its *left* edge in front of the robot's right shoulder is pulled by the
  right hand along an arc toward the chest; placo reaches that arc to 85° with a fixed
  pelvis (a door hinged on the right, pulled toward the hip, stalls near 50°).
* The fridge stands on a cabinet; the cabinet's drawer (its handle under the fridge door's
  sweep) is pulled by the same hand straight toward the robot.
* The table is on the left; the cup starts near the centre and is carried 30 cm to the
  left onto a small shelf standing on the table, by the left hand.

Units: metres, radians; world frame, x forward, y to the robot's left, z up.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lfo_bt.model.environment import Area, Articulation, EnvironmentModel, ObjectInfo, RobotMount

__all__ = [
    "ROBOT_BASE",
    "Box",
    "KitchenLayout",
    "nominal_layout",
    "sample_layout",
    "environment_model",
    "ENVIRONMENT_JSON",
]

ROBOT_BASE = (0.0, 0.0, 0.793)  # pelvis origin [m, world]
WIPE_XY = (0.42, 0.08)  # centre of the wipe area on the nominal table [m]: left of the cup, far enough from the shelf that the left hand wipes all of it
ENVIRONMENT_JSON = Path(__file__).resolve().parent / "environment.json"

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Box:
    """An axis-aligned box by its min and max corners [m, world]."""

    lo: Vec3
    hi: Vec3

    @property
    def center(self) -> Vec3:
        return tuple(round((a + b) / 2, 6) for a, b in zip(self.lo, self.hi))  # type: ignore[return-value]

    @property
    def size(self) -> Vec3:
        return tuple(round(b - a, 6) for a, b in zip(self.lo, self.hi))  # type: ignore[return-value]

    @property
    def half(self) -> Vec3:
        return tuple(round((b - a) / 2, 6) for a, b in zip(self.lo, self.hi))  # type: ignore[return-value]

    def shifted(self, d: Vec3) -> "Box":
        return Box(tuple(a + x for a, x in zip(self.lo, d)), tuple(b + x for b, x in zip(self.hi, d)))  # type: ignore[arg-type]


def _add(p: Vec3, d: Vec3) -> Vec3:
    return (p[0] + d[0], p[1] + d[1], p[2] + d[2])


@dataclass(frozen=True)
class KitchenLayout:
    """Nominal dimensions plus the per-reset offsets [m] of each piece of furniture.

    Offsets are small (≤ 1 cm) so the robot mount and every task stay feasible; the cup's
    and sponge's start positions vary more (±2 cm, any yaw), always inside their areas.
    """

    # --- table (left front) ---
    table: Box = Box((0.16, -0.06, 0.70), (0.62, 0.52, 0.74))  # the top slab
    # --- shelf standing on the table (a low open shelf) ---
    shelf: Box = Box((0.20, 0.20, 0.84), (0.46, 0.44, 0.86))  # its top board
    # --- cabinet with a drawer, right front; the fridge stands on it ---
    cabinet: Box = Box((0.44, -0.50, 0.0), (0.94, -0.08, 0.92))  # carcass outer bounds
    drawer_opening: Box = Box((0.44, -0.36, 0.76), (0.92, -0.10, 0.90))  # cavity
    drawer_travel: float = 0.20  # [m] closed stop 0 .. open stop
    handle_standoff: float = 0.10  # [m] bar axis to front face (thumb clearance, robots/g1/NOTES.md)
    handle_radius: float = 0.012  # [m]
    drawer_handle_z: tuple[float, float] = (0.775, 0.89)  # bar ends [m]
    # --- fridge on the cabinet: body, and a door hinged on its left edge ---
    fridge: Box = Box((0.532, -0.50, 0.92), (0.94, -0.08, 1.62))
    door_hinge: Vec3 = (0.50, -0.09, 0.94)  # on the outer face, left edge, door bottom
    door_width: float = 0.38  # [m] along -y from the hinge
    door_height: float = 0.66  # [m]
    door_thickness: float = 0.03  # [m]
    door_mass: float = 3.0  # [kg]
    door_open_stop: float = math.radians(100.0)  # [rad]
    door_handle_inset: float = 0.04  # [m] bar axis from the door's free edge
    door_handle_z: tuple[float, float] = (1.00, 1.26)  # bar ends [m]
    # --- free objects ---
    cup_radius: float = 0.028  # [m]
    cup_height: float = 0.09  # [m]
    cup_mass: float = 0.15  # [kg]
    cup_xy: tuple[float, float] = (0.27, 0.02)  # start, before randomization [m]
    cup_yaw: float = 0.0  # [rad]
    sponge_size: Vec3 = (0.09, 0.04, 0.07)  # full edges [m]: 4 cm across fits between the Dex3 palm and curled fingers; 7 cm tall: the palm (4.4 cm below the thumb) clears the table while thumb and lower finger hold its upper half
    sponge_mass: float = 0.03  # [kg]
    sponge_xy: tuple[float, float] = WIPE_XY  # the sponge starts on the wipe area
    sponge_yaw: float = 0.0
    # --- per-reset furniture offsets [m] ---
    table_offset: Vec3 = (0.0, 0.0, 0.0)
    shelf_offset: Vec3 = (0.0, 0.0, 0.0)
    cabinet_offset: Vec3 = (0.0, 0.0, 0.0)  # moves cabinet, drawer and fridge together
    #: where the robot starts, relative to its mount: (x [m], y [m], yaw [rad]) in the mount's
    #: frame.  Only a mobile mount can start elsewhere (its base joints carry it); a fixed
    #: stand stays at the mount.
    robot_start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int | None = None
    meta: dict = field(default_factory=dict, compare=False)

    # derived, offsets applied -------------------------------------------------------------
    @property
    def table_top_z(self) -> float:
        return self.table.hi[2] + self.table_offset[2]

    @property
    def shelf_top_z(self) -> float:
        return self.shelf.hi[2] + self.table_offset[2] + self.shelf_offset[2]

    def shelf_box(self) -> Box:
        return self.shelf.shifted(_add(self.table_offset, self.shelf_offset))

    def table_box(self) -> Box:
        return self.table.shifted(self.table_offset)

    def cabinet_box(self) -> Box:
        return self.cabinet.shifted(self.cabinet_offset)

    def drawer_box(self) -> Box:
        return self.drawer_opening.shifted(self.cabinet_offset)

    def fridge_box(self) -> Box:
        return self.fridge.shifted(self.cabinet_offset)

    def hinge(self) -> Vec3:
        return _add(self.door_hinge, self.cabinet_offset)

    def drawer_handle_xyz(self) -> Vec3:
        o = self.drawer_box()
        return (o.lo[0] - self.handle_standoff, (o.lo[1] + o.hi[1]) / 2, sum(self.drawer_handle_z) / 2 + self.cabinet_offset[2])

    def door_handle_xyz(self) -> Vec3:
        h = self.hinge()
        return (h[0] - self.handle_standoff, h[1] - self.door_width + self.door_handle_inset, sum(self.door_handle_z) / 2 + self.cabinet_offset[2])

    def cup_position(self) -> Vec3:
        """Cup centre at rest on the table [m, world]."""
        return (self.cup_xy[0], self.cup_xy[1], self.table_top_z + self.cup_height / 2)

    def sponge_position(self) -> Vec3:
        return (self.sponge_xy[0], self.sponge_xy[1], self.table_top_z + self.sponge_size[2] / 2)


def nominal_layout() -> KitchenLayout:
    """The layout without randomization (what ``environment.json`` describes)."""
    return KitchenLayout()


def sample_layout(seed: int | None = None, randomize: bool = False) -> KitchenLayout:
    """A layout for one reset: nominal, or with seeded offsets when ``randomize``.

    Cup start: ±2 cm in x and y, any yaw (it is a cylinder, the yaw only shows in the
    physics of the contact); sponge ±1.5 cm and ±0.2 rad yaw; table, shelf, cabinet+fridge
    ±1 cm in x and y.
    """
    base = nominal_layout()
    if not randomize:
        return replace(base, seed=seed)
    rng = np.random.default_rng(seed)

    def u(a: float) -> float:
        return float(rng.uniform(-a, a))

    table_off = (u(0.01), u(0.01), 0.0)
    return replace(
        base,
        seed=seed,
        table_offset=table_off,
        shelf_offset=(u(0.01), u(0.01), 0.0),
        cabinet_offset=(u(0.01), u(0.01), 0.0),
        cup_xy=(base.cup_xy[0] + table_off[0] + u(0.02), base.cup_xy[1] + table_off[1] + u(0.02)),
        cup_yaw=float(rng.uniform(-math.pi, math.pi)),
        sponge_xy=(base.sponge_xy[0] + table_off[0] + u(0.015), base.sponge_xy[1] + table_off[1] + u(0.015)),
        sponge_yaw=float(rng.uniform(-0.2, 0.2)),
    )


def _area(name: str, box: Box) -> Area:
    return Area(name=name, center=box.center, size=box.size)


def environment_model(layout: KitchenLayout) -> EnvironmentModel:
    """The environment model of ``layout``: areas as named boxes, objects, articulations.

    Areas sit *on* their surfaces: a slab from the surface up by 12 cm, so the centre of an
    object resting there is inside (``Area.contains``).
    """
    t, s = layout.table_box(), layout.shelf_box()
    slab = 0.12
    table_top = Box((t.lo[0], t.lo[1], t.hi[2]), (t.hi[0], t.hi[1], t.hi[2] + slab))
    shelf_top = Box((s.lo[0], s.lo[1], s.hi[2]), (s.hi[0], s.hi[1], s.hi[2] + slab))
    # the wipe area: a patch of the table between the cup and the shelf
    wipe_c = (WIPE_XY[0] + layout.table_offset[0], WIPE_XY[1] + layout.table_offset[1])
    wipe = Box((wipe_c[0] - 0.07, wipe_c[1] - 0.045, t.hi[2]), (wipe_c[0] + 0.07, wipe_c[1] + 0.045, t.hi[2] + 0.06))
    r = 0.03
    dh = layout.drawer_handle_xyz()
    dz = layout.drawer_handle_z
    drawer_handle = Box((dh[0] - r, dh[1] - r, dz[0] + layout.cabinet_offset[2]), (dh[0] + r, dh[1] + r, dz[1] + layout.cabinet_offset[2]))
    fh = layout.door_handle_xyz()
    fz = layout.door_handle_z
    door_handle = Box((fh[0] - r, fh[1] - r, fz[0] + layout.cabinet_offset[2]), (fh[0] + r, fh[1] + r, fz[1] + layout.cabinet_offset[2]))
    f = layout.fridge_box()
    fridge_inside = Box((f.lo[0] + 0.04, f.lo[1] + 0.04, f.lo[2] + 0.04), (f.hi[0] - 0.04, f.hi[1] - 0.04, f.lo[2] + 0.30))
    d = layout.drawer_box()
    drawer_inside = Box((d.lo[0] + 0.04, d.lo[1] + 0.03, d.lo[2] + 0.02), (d.hi[0] - 0.06, d.hi[1] - 0.03, d.hi[2] - 0.02))
    h = layout.hinge()
    articulations = [
        Articulation(
            name="fridge-door",
            kind="revolute",
            joint="fridge_door_hinge",
            handle_area="fridge-door-handle",
            axis=(0.0, 0.0, -1.0),  # positive angle opens (swings toward the robot)
            anchor=(round(h[0], 6), round(h[1], 6), round(h[2], 6)),
            range=(0.0, round(layout.door_open_stop, 6)),
        ),
        Articulation(
            name="drawer",
            kind="prismatic",
            joint="drawer_slide",
            handle_area="drawer-handle",
            axis=(-1.0, 0.0, 0.0),  # positive travel opens (toward the robot)
            anchor=tuple(round(v, 6) for v in dh),  # type: ignore[arg-type]
            range=(0.0, layout.drawer_travel),
        ),
    ]
    return EnvironmentModel(
        scene="kitchen",
        robot=RobotMount(base_position=ROBOT_BASE, base_quaternion=(1.0, 0.0, 0.0, 0.0)),
        areas=[
            _area("table-top", table_top),
            _area("shelf-top", shelf_top),
            _area("wipe-area", wipe),
            _area("fridge-door-handle", door_handle),
            _area("drawer-handle", drawer_handle),
            _area("fridge-inside", fridge_inside),
            _area("drawer-inside", drawer_inside),
        ],
        objects=[
            ObjectInfo(name="cup", attributes={"color": "red", "shape": "cylinder"}, area="table-top", body="cup", position=tuple(layout.cup_position()),
                       size=(2 * layout.cup_radius, 2 * layout.cup_radius, layout.cup_height)),
            ObjectInfo(name="sponge", attributes={"color": "yellow", "shape": "box"}, area="wipe-area", body="sponge", position=tuple(layout.sponge_position()),
                       size=tuple(layout.sponge_size)),
        ],
        articulations=articulations,
    )


def _round(o):
    if isinstance(o, float):
        return round(o, 6)
    if isinstance(o, dict):
        return {k: _round(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_round(v) for v in o]
    return o


def environment_json(layout: KitchenLayout | None = None) -> str:
    """``environment.json`` text for ``layout`` (default: nominal)."""
    env = environment_model(layout or nominal_layout())
    return json.dumps(_round(env.model_dump(mode="json")), indent=2) + "\n"


if __name__ == "__main__":  # regenerate environment.json from the nominal layout
    ENVIRONMENT_JSON.write_text(environment_json())
    print(f"wrote {ENVIRONMENT_JSON}")
