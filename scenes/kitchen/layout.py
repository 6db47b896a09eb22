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
from lfo_bt.model.floorplan import disc_touches, polygons_overlap

__all__ = [
    "ROBOT_BASE",
    "Box",
    "KitchenLayout",
    "nominal_layout",
    "sample_layout",
    "layout_problems",
    "Placement",
    "Variation",
    "KITCHEN",
    "STAND",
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


@dataclass(frozen=True)
class Placement:
    """Where a piece of furniture stands: the planar rigid motion p ↦ R(yaw)·p + t.

    Furniture is built at its nominal world coordinates inside a static body; the body's
    pose *is* the placement (``body_pos = t``, ``body_quat`` = the yaw), so a backend moves and
    turns furniture between resets by writing the body's pose, without recompiling.
    """

    yaw: float = 0.0  #: turn about the world z [rad]
    t: Vec3 = (0.0, 0.0, 0.0)  #: translation [m, world]

    @staticmethod
    def about(pivot: Vec3, offset: Vec3, yaw: float) -> "Placement":
        """Turned ``yaw`` about the vertical through ``pivot``, then shifted by ``offset``."""
        c, s = math.cos(yaw), math.sin(yaw)
        rp = (c * pivot[0] - s * pivot[1], s * pivot[0] + c * pivot[1], pivot[2])
        return Placement(yaw, tuple(pv + o - r for pv, o, r in zip(pivot, offset, rp)))  # type: ignore[arg-type]

    def rotate(self, v: Vec3) -> Vec3:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])

    def apply(self, p: Vec3) -> Vec3:
        r = self.rotate(p)
        return (r[0] + self.t[0], r[1] + self.t[1], r[2] + self.t[2])

    def then(self, inner: "Placement") -> "Placement":
        """This placement after ``inner``: a piece placed by ``inner`` on furniture placed by this."""
        return Placement(self.yaw + inner.yaw, self.apply(inner.t))

    @property
    def quat(self) -> tuple[float, float, float, float]:
        """[w, x, y, z]."""
        return (math.cos(self.yaw / 2), 0.0, 0.0, math.sin(self.yaw / 2))

    def footprint(self, box: "Box") -> np.ndarray:
        """The 4 floor-plan corners [m, world] of nominal ``box`` so placed."""
        lo, hi = box.lo, box.hi
        return np.array([self.apply((x, y, 0.0))[:2] for x, y in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1]))])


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
    # --- per-reset furniture placements: offsets [m] and turns about z [rad] ---
    # each piece turns about the vertical through its own nominal centre; the shelf is placed
    # on the table and the fridge on the cabinet, so their values are relative to those
    table_offset: Vec3 = (0.0, 0.0, 0.0)
    table_yaw: float = 0.0
    shelf_offset: Vec3 = (0.0, 0.0, 0.0)  # on the table
    shelf_yaw: float = 0.0
    cabinet_offset: Vec3 = (0.0, 0.0, 0.0)  # moves cabinet, drawer and fridge together
    cabinet_yaw: float = 0.0
    fridge_offset: Vec3 = (0.0, 0.0, 0.0)  # on the cabinet
    fridge_yaw: float = 0.0
    door_frictionloss: float = 0.2  # [N m] the door's hinge and seal
    #: where the robot starts, relative to its mount: (x [m], y [m], yaw [rad]) in the mount's
    #: frame.  Only a mobile mount can start elsewhere (its base joints carry it); a fixed
    #: stand stays at the mount.
    robot_start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int | None = None
    meta: dict = field(default_factory=dict, compare=False)

    # derived, placements applied ---------------------------------------------------------
    def table_placement(self) -> Placement:
        return Placement.about(self.table.center, self.table_offset, self.table_yaw)

    def shelf_placement(self) -> Placement:
        return self.table_placement().then(Placement.about(self.shelf.center, self.shelf_offset, self.shelf_yaw))

    def cabinet_placement(self) -> Placement:
        return Placement.about(self.cabinet.center, self.cabinet_offset, self.cabinet_yaw)

    def fridge_placement(self) -> Placement:
        return self.cabinet_placement().then(Placement.about(self.fridge.center, self.fridge_offset, self.fridge_yaw))

    @property
    def table_top_z(self) -> float:
        return self.table.hi[2] + self.table_offset[2]

    @property
    def shelf_top_z(self) -> float:
        return self.shelf.hi[2] + self.table_offset[2] + self.shelf_offset[2]

    def _unturned(self, *yaws: float) -> None:
        if any(abs(y) > 1e-12 for y in yaws):
            raise ValueError("an axis-aligned box of turned furniture: use the placement and the oriented areas")

    def drawer_box(self) -> Box:
        """The drawer's cavity, shifted (axis-aligned: only for an unturned cabinet)."""
        self._unturned(self.cabinet_yaw)
        return self.drawer_opening.shifted(self.cabinet_offset)

    def fridge_box(self) -> Box:
        """The fridge's body, shifted (axis-aligned: only for an unturned cabinet and fridge)."""
        self._unturned(self.cabinet_yaw, self.fridge_yaw)
        return self.fridge.shifted(self.fridge_placement().t)

    def hinge(self) -> Vec3:
        return self.fridge_placement().apply(self.door_hinge)

    def drawer_handle_xyz(self) -> Vec3:
        o = self.drawer_opening
        return self.cabinet_placement().apply((o.lo[0] - self.handle_standoff, (o.lo[1] + o.hi[1]) / 2, sum(self.drawer_handle_z) / 2))

    def door_handle_xyz(self) -> Vec3:
        h = self.door_hinge
        return self.fridge_placement().apply((h[0] - self.handle_standoff, h[1] - self.door_width + self.door_handle_inset, sum(self.door_handle_z) / 2))

    def drawer_axis(self) -> Vec3:
        """The drawer's opening direction [world]: out of the cabinet's front."""
        return self.cabinet_placement().rotate((-1.0, 0.0, 0.0))

    def cup_position(self) -> Vec3:
        """Cup centre at rest on the table [m, world]."""
        return (self.cup_xy[0], self.cup_xy[1], self.table_top_z + self.cup_height / 2)

    def sponge_position(self) -> Vec3:
        return (self.sponge_xy[0], self.sponge_xy[1], self.table_top_z + self.sponge_size[2] / 2)


def nominal_layout() -> KitchenLayout:
    """The layout without randomization (what ``environment.json`` describes)."""
    return KitchenLayout()


@dataclass(frozen=True)
class Variation:
    """How far ``--randomize`` moves things: each draw is uniform in ± the bound.

    ``KITCHEN`` is the variation a walking robot meets (issue 13): furniture ±8 cm and ±10°,
    the robot's start ±10 cm and ±15°, the cup anywhere on the free table top within
    ``cup_reach_m`` of the table's front edge (the edge toward the robot's mount) and a hand's
    width (:data:`HAND_ROOM_M`) from the shelf, the sponge ±5 cm, the cup's radius and height
    ±15 %, the door's hinge friction ×0.5–2.  **Not** the whole table top: the robot walks in
    straight lines and does not go round furniture, so a cup at the table's far side (it is
    46 cm deep) is out of its reach from the front; 20 cm is where a robot standing at the
    edge still has the cup in its grasp zone (``lfo_bt.decoder.stance.GRASP_ZONE``: up to
    31 cm ahead of a pelvis that keeps 12 cm from the edge).
    ``STAND`` is what a robot bolted to a stand is given (±1 cm furniture, the cup ±2 cm, the
    sponge ±1.5 cm): a fixed mount cannot walk to furniture that moved, so its benchmarks keep
    the envelope it reaches.
    """

    furniture_m: float
    furniture_rad: float
    robot_m: float
    robot_rad: float
    sponge_m: float
    cup_reach_m: float | None  #: the cup anywhere this deep into the table top [m]; None: about its nominal place
    cup_size_fraction: float
    hinge_friction_factor: tuple[float, float]


KITCHEN = Variation(0.08, math.radians(10.0), 0.10, math.radians(15.0), 0.05, 0.20, 0.15, (0.5, 2.0))
STAND = Variation(0.01, 0.0, 0.0, 0.0, 0.015, None, 0.0, (1.0, 1.0))
VARIATIONS = {"kitchen": KITCHEN, "stand": STAND}

#: The robot's floor-plan radius around the pelvis [m] (the pelvis and torso, from the table's
#: height down): a sampled start keeps it clear of the table and the cabinet.
ROBOT_FOOTPRINT_M = 0.12
#: The robot's start pose above the table top, forearms and fingers forward, as a box in its own
#: frame (x forward, y left) [m]: measured from the G1's collision geoms at the start pose
#: (x −0.07…0.42, y ±0.19, z 0.77…1.32).  A sampled start keeps it clear of the shelf, the
#: cabinet and the fridge (all reach that height).
ROBOT_START_BOX = Box((-0.07, -0.19, 0.0), (0.42, 0.19, 0.0))
#: Furniture footprints keep this gap [m]; the cup keeps it from the shelf and the sponge,
#: and from the table's edges.
CLEARANCE_M = 0.01
CUP_CLEARANCE_M = 0.03
#: A free object stands at least this far from the shelf [m]: room for the hand that grasps it
#: (a Dex3 hand's thickness and thumb; nearer, the back of the hand met the shelf's side).
HAND_ROOM_M = 0.08
#: Redraws before a layout is given up on (each draw is checked; interpenetrating ones are redrawn).
MAX_DRAWS = 500
MAX_OBJECT_DRAWS = 100


def layout_problems(L: KitchenLayout) -> list[str]:
    """Why a layout is not one a kitchen could have (empty: it is): furniture through
    furniture, the shelf off the table, the opened drawer into the shelf, the robot starting
    inside furniture, the cup or the sponge off the table or under the shelf."""
    out = []
    tab, cab = L.table_placement().footprint(L.table), L.cabinet_placement().footprint(L.cabinet)
    shelf = L.shelf_placement().footprint(L.shelf)
    if polygons_overlap(tab, cab, CLEARANCE_M):
        out.append("table into cabinet")
    tl = L.table_placement()
    # the shelf stands on the table: its corners, in the table's frame, inside the top
    inv = Placement.about((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -tl.yaw)
    for c in shelf:
        x, y, _ = inv.apply((c[0] - tl.t[0], c[1] - tl.t[1], 0.0))
        if not (L.table.lo[0] <= x <= L.table.hi[0] and L.table.lo[1] <= y <= L.table.hi[1]):
            out.append("shelf off the table")
            break
    o = L.drawer_opening
    sweep = Box((o.lo[0] - L.drawer_travel - L.handle_standoff - 0.02, o.lo[1], 0.0), (o.lo[0], o.hi[1], 0.0))
    if polygons_overlap(L.cabinet_placement().footprint(sweep), shelf, CLEARANCE_M):
        out.append("opened drawer into shelf")
    rs = L.robot_start
    robot_xy = np.array([ROBOT_BASE[0] + rs[0], ROBOT_BASE[1] + rs[1]])
    for name, poly in (("table", tab), ("cabinet", cab)):
        if disc_touches(robot_xy, ROBOT_FOOTPRINT_M, poly):
            out.append(f"robot starts in the {name}")
    arms = Placement(rs[2], (robot_xy[0], robot_xy[1], 0.0)).footprint(ROBOT_START_BOX)
    # the handles stand out in front of their faces (toward -x), bar and posts
    o, hn, r = L.drawer_opening, L.door_hinge, L.handle_radius + CLEARANCE_M
    dy, fy = (o.lo[1] + o.hi[1]) / 2, hn[1] - L.door_width + L.door_handle_inset
    drawer_handle = L.cabinet_placement().footprint(Box((o.lo[0] - L.handle_standoff - r, dy - r, 0.0), (o.lo[0], dy + r, 0.0)))
    door_handle = L.fridge_placement().footprint(Box((hn[0] - L.handle_standoff - r, fy - r, 0.0), (hn[0], fy + r, 0.0)))
    for name, poly in (("shelf", shelf), ("cabinet", cab), ("fridge", L.fridge_placement().footprint(L.fridge)),
                       ("drawer's handle", drawer_handle), ("fridge's handle", door_handle)):
        if polygons_overlap(arms, poly, CLEARANCE_M):
            out.append(f"robot's arms start in the {name}")
    for name, xy, r in (("cup", L.cup_xy, L.cup_radius), ("sponge", L.sponge_xy, 0.5 * math.hypot(L.sponge_size[0], L.sponge_size[1]))):
        x, y, _ = inv.apply((xy[0] - tl.t[0], xy[1] - tl.t[1], 0.0))
        t = L.table
        if not (t.lo[0] + r + CLEARANCE_M <= x <= t.hi[0] - r - CLEARANCE_M and t.lo[1] + r + CLEARANCE_M <= y <= t.hi[1] - r - CLEARANCE_M):
            out.append(f"{name} off the table")
        if disc_touches(np.asarray(xy, float), r + (HAND_ROOM_M if name == "cup" else CUP_CLEARANCE_M), shelf):
            out.append(f"{name} under the shelf")
    sp = L.sponge_xy
    if math.hypot(L.cup_xy[0] - sp[0], L.cup_xy[1] - sp[1]) < L.cup_radius + 0.5 * math.hypot(*L.sponge_size[:2]) + CUP_CLEARANCE_M:
        out.append("cup on the sponge")
    return out


def sample_layout(seed: int | None = None, randomize: bool = False, variation: str | Variation = "kitchen") -> KitchenLayout:
    """A layout for one reset: nominal, or a seeded draw of ``variation`` when ``randomize``.

    ``"kitchen"`` (:data:`KITCHEN`) draws every piece of furniture, the robot's start, the cup
    (anywhere on the table top clear of the shelf and the sponge, any yaw), the sponge, the
    cup's size and the door's friction; draws that are not a possible kitchen
    (:func:`layout_problems`) are redrawn, so the bounds are those of a truncated uniform
    distribution.  ``"stand"`` (:data:`STAND`) is the small variation of a fixed mount, drawn
    exactly as before issue 13 so that fixed-mount seeds keep their layouts.
    """
    base = nominal_layout()
    if not randomize:
        return replace(base, seed=seed)
    v = VARIATIONS[variation] if isinstance(variation, str) else variation
    rng = np.random.default_rng(seed)

    def u(a: float) -> float:
        return float(rng.uniform(-a, a))

    if v == STAND:  # the pre-issue-13 draw, in its order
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
            meta={"variation": "stand"},
        )
    rejected: dict[str, int] = {}
    draws = [0, 0]
    while draws[0] < MAX_DRAWS:
        furniture = _draw_furniture(base, v, u, rejected, draws)
        for _ in range(MAX_OBJECT_DRAWS if furniture is not None else 0):
            lay = _draw_objects(furniture, base, v, rng, u, rejected, draws)
            if lay is not None:
                return replace(lay, seed=seed, meta={"variation": "kitchen" if v == KITCHEN else "custom", "draws": draws, "redrawn": rejected})
    raise ValueError(f"seed {seed}: no possible kitchen in {MAX_DRAWS} draws ({rejected})")


def _count(why: list[str], rejected: dict[str, int]) -> None:
    for w in why:
        rejected[w] = rejected.get(w, 0) + 1


def _draw_furniture(base: KitchenLayout, v: Variation, u, rejected: dict[str, int], draws: list[int]) -> KitchenLayout | None:
    """Furniture and the robot's start, redrawn until no two pieces (nor the robot) meet."""
    fm, fr = v.furniture_m, v.furniture_rad
    while draws[0] < MAX_DRAWS:
        draws[0] += 1
        cand = replace(
            base,
            table_offset=(u(fm), u(fm), 0.0), table_yaw=u(fr),
            shelf_offset=(u(fm), u(fm), 0.0), shelf_yaw=u(fr),
            cabinet_offset=(u(fm), u(fm), 0.0), cabinet_yaw=u(fr),
            fridge_offset=(u(fm), u(fm), 0.0), fridge_yaw=u(fr),
            robot_start=(u(v.robot_m), u(v.robot_m), u(v.robot_rad)),
            door_frictionloss=base.door_frictionloss * float(np.exp(u(0.5 * math.log(v.hinge_friction_factor[1] / v.hinge_friction_factor[0]))
                                                                    + 0.5 * math.log(v.hinge_friction_factor[0] * v.hinge_friction_factor[1]))),
        )
        why = [w for w in layout_problems(cand) if not w.startswith(("cup", "sponge"))]
        _count(why, rejected)
        if not why:
            return cand
    return None


def _draw_objects(lay: KitchenLayout, base: KitchenLayout, v: Variation, rng: np.random.Generator, u, rejected: dict[str, int],
                  draws: list[int]) -> KitchenLayout | None:
    """One draw of the sponge (about its nominal place on the moved table) and the cup
    (anywhere on the table top's front band, or about its nominal place); None if they do not fit."""
    draws[1] += 1
    tp, t = lay.table_placement(), lay.table
    sx, sy, _ = tp.apply((base.sponge_xy[0] + u(v.sponge_m), base.sponge_xy[1] + u(v.sponge_m), 0.0))
    if v.cup_reach_m is not None:
        cx, cy, _ = tp.apply((float(rng.uniform(t.lo[0], t.lo[0] + v.cup_reach_m)), float(rng.uniform(t.lo[1], t.hi[1])), 0.0))
    else:
        cx, cy, _ = tp.apply((base.cup_xy[0] + u(0.02), base.cup_xy[1] + u(0.02), 0.0))
    cand = replace(
        lay, cup_xy=(cx, cy), sponge_xy=(sx, sy), sponge_yaw=u(0.2) + tp.yaw, cup_yaw=u(math.pi),
        cup_radius=base.cup_radius * (1.0 + u(v.cup_size_fraction)),
        cup_height=base.cup_height * (1.0 + u(v.cup_size_fraction)),
    )
    why = layout_problems(cand)
    _count(why, rejected)
    return None if why else cand


def _area(name: str, box: Box, where: Placement | None = None) -> Area:
    """Area ``name``: nominal ``box`` placed by ``where`` (its centre moved, its yaw taken)."""
    where = where or Placement()
    c = where.apply(box.center)
    return Area(name=name, center=tuple(round(v, 6) for v in c), size=box.size, yaw=round(where.yaw, 6))


def environment_model(layout: KitchenLayout) -> EnvironmentModel:
    """The environment model of ``layout``: areas as named boxes, objects, articulations.

    Areas sit *on* their surfaces: a slab from the surface up by 12 cm, so the centre of an
    object resting there is inside (``Area.contains``).  Each area turns with its furniture.
    """
    t, s, L = layout.table, layout.shelf, layout
    slab = 0.12
    table_at, shelf_at, cab_at, fridge_at = L.table_placement(), L.shelf_placement(), L.cabinet_placement(), L.fridge_placement()
    table_top = Box((t.lo[0], t.lo[1], t.hi[2]), (t.hi[0], t.hi[1], t.hi[2] + slab))
    shelf_top = Box((s.lo[0], s.lo[1], s.hi[2]), (s.hi[0], s.hi[1], s.hi[2] + slab))
    # the wipe area: a patch of the table between the cup and the shelf
    wipe = Box((WIPE_XY[0] - 0.07, WIPE_XY[1] - 0.045, t.hi[2]), (WIPE_XY[0] + 0.07, WIPE_XY[1] + 0.045, t.hi[2] + 0.06))
    r = 0.03
    o = L.drawer_opening
    dh_nom = (o.lo[0] - L.handle_standoff, (o.lo[1] + o.hi[1]) / 2)
    drawer_handle = Box((dh_nom[0] - r, dh_nom[1] - r, L.drawer_handle_z[0]), (dh_nom[0] + r, dh_nom[1] + r, L.drawer_handle_z[1]))
    hn = L.door_hinge
    fh_nom = (hn[0] - L.handle_standoff, hn[1] - L.door_width + L.door_handle_inset)
    door_handle = Box((fh_nom[0] - r, fh_nom[1] - r, L.door_handle_z[0]), (fh_nom[0] + r, fh_nom[1] + r, L.door_handle_z[1]))
    f = L.fridge
    fridge_inside = Box((f.lo[0] + 0.04, f.lo[1] + 0.04, f.lo[2] + 0.04), (f.hi[0] - 0.04, f.hi[1] - 0.04, f.lo[2] + 0.30))
    drawer_inside = Box((o.lo[0] + 0.04, o.lo[1] + 0.03, o.lo[2] + 0.02), (o.hi[0] - 0.06, o.hi[1] - 0.03, o.hi[2] - 0.02))
    dh = layout.drawer_handle_xyz()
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
            axis=tuple(round(v, 6) for v in layout.drawer_axis()),  # type: ignore[arg-type]  # positive travel opens (out of the cabinet)
            anchor=tuple(round(v, 6) for v in dh),  # type: ignore[arg-type]
            range=(0.0, layout.drawer_travel),
        ),
    ]
    return EnvironmentModel(
        scene="kitchen",
        robot=RobotMount(base_position=ROBOT_BASE, base_quaternion=(1.0, 0.0, 0.0, 0.0)),
        areas=[
            _area("table-top", table_top, table_at),
            _area("shelf-top", shelf_top, shelf_at),
            _area("wipe-area", wipe, table_at),
            _area("fridge-door-handle", door_handle, fridge_at),
            _area("drawer-handle", drawer_handle, cab_at),
            _area("fridge-inside", fridge_inside, fridge_at),
            _area("drawer-inside", drawer_inside, cab_at),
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
