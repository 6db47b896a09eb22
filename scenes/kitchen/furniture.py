"""The kitchen's furniture and objects, added to an ``MjSpec`` from a :class:`KitchenLayout`.

Everything is built from primitives (boxes, cylinders, capsules): mesh–mesh contacts cost
the G1 scene 10× in speed, and primitives make the contact normals at a handle or under
a cup predictable.  Static furniture goes straight into the world body; the fridge door
(hinge) and the drawer (slide) are bodies with one joint each whose limits are the closed
and open stops; the cup and the sponge are free bodies.  Nothing here is welded or driven:
the door, drawer, cup and sponge move only when something pushes them.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from scenes.g1 import WORLD_CONAFFINITY, WORLD_CONTYPE
from scenes.kitchen.layout import Box, KitchenLayout, Placement

__all__ = ["add_kitchen", "add_stage", "add_cabinet_and_drawer", "add_door_unit", "look_at_xyaxes"]

WOOD = (0.62, 0.46, 0.32, 1.0)
WHITE = (0.9, 0.9, 0.92, 1.0)
STEEL = (0.55, 0.57, 0.6, 1.0)
RED = (0.85, 0.08, 0.08, 1.0)
YELLOW = (0.95, 0.85, 0.2, 1.0)


def _geom(body: mujoco.MjsBody, name: str, kind: mujoco.mjtGeom, size, pos, rgba, quat=None, friction=1.0, mass=None):
    g = body.add_geom()
    g.name = name
    g.type = kind
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    if quat is not None:
        g.quat = list(quat)
    g.rgba = list(rgba)
    g.contype, g.conaffinity = WORLD_CONTYPE, WORLD_CONAFFINITY
    g.friction = [friction, 0.005, 0.0001]
    g.condim = 4
    if mass is not None:
        g.mass = mass
    return g


def _box(body: mujoco.MjsBody, name: str, box: Box, origin=(0.0, 0.0, 0.0), rgba=WOOD, **kw):
    """A box geom spanning ``box`` (world coordinates) in a body whose origin is ``origin``."""
    c = np.asarray(box.center) - np.asarray(origin)
    return _geom(body, name, mujoco.mjtGeom.mjGEOM_BOX, box.half, c, rgba, **kw)


def _static(spec: mujoco.MjSpec, name: str, where: Placement) -> mujoco.MjsBody:
    """A static body (no joint) so furniture parts are grouped and named.

    Its geoms are placed at their *nominal* world coordinates; the body's pose is the
    furniture's randomized placement (offset and turn), so a backend can move furniture
    between resets by writing ``model.body_pos``/``body_quat`` without recompiling
    (jointless bodies: nothing moves after reset).
    """
    b = spec.worldbody.add_body()
    b.name = name
    b.pos = list(where.t)
    b.quat = list(where.quat)
    return b


def _add_table(spec: mujoco.MjSpec, L: KitchenLayout) -> None:
    t = L.table
    body = _static(spec, "table", L.table_placement())
    _box(body, "table_top", t)
    leg = 0.025
    for i, (x, y) in enumerate(((t.lo[0] + leg, t.lo[1] + leg), (t.lo[0] + leg, t.hi[1] - leg), (t.hi[0] - leg, t.lo[1] + leg), (t.hi[0] - leg, t.hi[1] - leg))):
        _box(body, f"table_leg{i}", Box((x - leg, y - leg, 0.0), (x + leg, y + leg, t.lo[2])))


def _add_shelf(spec: mujoco.MjSpec, L: KitchenLayout) -> None:
    s = L.shelf
    body = _static(spec, "shelf", L.shelf_placement())
    _box(body, "shelf_top", s, rgba=WHITE)
    base = L.table.hi[2]
    w = 0.02
    _box(body, "shelf_side_r", Box((s.lo[0], s.lo[1], base), (s.hi[0], s.lo[1] + w, s.lo[2])), rgba=WHITE)
    _box(body, "shelf_side_l", Box((s.lo[0], s.hi[1] - w, base), (s.hi[0], s.hi[1], s.lo[2])), rgba=WHITE)


def add_cabinet_and_drawer(spec: mujoco.MjSpec, L: KitchenLayout) -> None:
    """A cabinet carcass with one drawer on a slide (its closed and open stops are the joint limits)."""
    c, o = L.cabinet, L.drawer_opening
    body = _static(spec, "cabinet", L.cabinet_placement())
    _box(body, "cabinet_base", Box(c.lo, (c.hi[0], c.hi[1], o.lo[2])), rgba=WHITE)
    _box(body, "cabinet_top", Box((c.lo[0], c.lo[1], o.hi[2]), c.hi), rgba=WHITE)
    _box(body, "cabinet_side_r", Box((c.lo[0], c.lo[1], o.lo[2]), (c.hi[0], o.lo[1], o.hi[2])), rgba=WHITE)
    _box(body, "cabinet_side_l", Box((c.lo[0], o.hi[1], o.lo[2]), (c.hi[0], c.hi[1], o.hi[2])), rgba=WHITE)
    _box(body, "cabinet_back", Box((o.hi[0], o.lo[1], o.lo[2]), (c.hi[0], o.hi[1], o.hi[2])), rgba=WHITE)

    # the drawer: origin at the centre of its front face (closed), sliding along -x
    front = (o.lo[0], (o.lo[1] + o.hi[1]) / 2, (o.lo[2] + o.hi[2]) / 2)
    d = body.add_body()
    d.name = "drawer"
    d.pos = list(front)
    j = d.add_joint()
    j.name = "drawer_slide"
    j.type = mujoco.mjtJoint.mjJNT_SLIDE
    j.axis = [-1.0, 0.0, 0.0]
    j.range = [0.0, L.drawer_travel]
    j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    j.damping = [3.0, 0.0, 0.0]  # [N s/m] runners
    j.frictionloss = 0.5  # [N]
    j.armature = 0.05
    gap, wall, depth = 0.005, 0.012, 0.40
    hw, hh = (o.hi[1] - o.lo[1]) / 2 - gap, (o.hi[2] - o.lo[2]) / 2 - gap
    F = lambda x0, x1, y0, y1, z0, z1: Box((x0, y0, z0), (x1, y1, z1))  # noqa: E731  (local coordinates)
    _box(d, "drawer_front", F(0.0, 0.02, -hw, hw, -hh, hh), rgba=WHITE, mass=0.4)
    _box(d, "drawer_bottom", F(0.02, depth, -hw, hw, -hh, -hh + wall), rgba=WOOD, mass=0.3)
    _box(d, "drawer_side_r", F(0.02, depth, -hw, -hw + wall, -hh, hh - 0.03), rgba=WOOD, mass=0.1)
    _box(d, "drawer_side_l", F(0.02, depth, hw - wall, hw, -hh, hh - 0.03), rgba=WOOD, mass=0.1)
    _box(d, "drawer_back", F(depth - wall, depth, -hw, hw, -hh, hh - 0.03), rgba=WOOD, mass=0.1)
    _handle(d, "drawer_handle", L.handle_standoff, 0.0, (L.drawer_handle_z[0] - front[2], L.drawer_handle_z[1] - front[2]), L.handle_radius)


def _handle(body: mujoco.MjsBody, name: str, standoff: float, y: float, z: tuple[float, float], radius: float) -> None:
    """A vertical bar ``standoff`` [m] in front of a face at local x=0 (toward -x), on two posts."""
    z0, z1 = z
    bar = _geom(body, name, mujoco.mjtGeom.mjGEOM_CAPSULE, (radius, (z1 - z0) / 2), (-standoff, y, (z0 + z1) / 2), STEEL, mass=0.05)
    bar.friction = [1.2, 0.005, 0.0001]
    post_r = 0.007
    for k, zp in enumerate((z0 + 0.008, z1 - 0.008)):
        # posts along x, from the bar to the face
        _geom(
            body,
            f"{name}_post{k}",
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            (post_r, standoff / 2),
            (-standoff / 2, y, zp),
            STEEL,
            quat=(math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0),
            mass=0.02,
        )


def add_door_unit(spec: mujoco.MjSpec, L: KitchenLayout) -> None:
    """A cupboard (the kitchen's fridge) with a door hinged on its left edge, handle on the right."""
    f = L.fridge
    body = _static(spec, "fridge", L.fridge_placement())
    w = 0.02
    _box(body, "fridge_back", Box((f.hi[0] - w, f.lo[1], f.lo[2]), f.hi), rgba=WHITE)
    _box(body, "fridge_bottom", Box(f.lo, (f.hi[0], f.hi[1], f.lo[2] + w)), rgba=WHITE)
    _box(body, "fridge_top", Box((f.lo[0], f.lo[1], f.hi[2] - w), f.hi), rgba=WHITE)
    _box(body, "fridge_side_r", Box(f.lo, (f.hi[0], f.lo[1] + w, f.hi[2])), rgba=WHITE)
    _box(body, "fridge_side_l", Box((f.lo[0], f.hi[1] - w, f.lo[2]), f.hi), rgba=WHITE)
    _box(body, "fridge_shelf", Box((f.lo[0] + w, f.lo[1] + w, f.lo[2] + 0.32), (f.hi[0] - w, f.hi[1] - w, f.lo[2] + 0.335)), rgba=WHITE)

    # the door: origin on its hinge axis (outer face, hinge-side edge, bottom)
    h = L.door_hinge
    door = body.add_body()
    door.name = "fridge_door"
    door.pos = list(h)
    j = door.add_joint()
    j.name = "fridge_door_hinge"
    j.type = mujoco.mjtJoint.mjJNT_HINGE
    j.axis = [0.0, 0.0, -1.0]  # positive angle swings the free edge toward the robot
    j.range = [0.0, L.door_open_stop]
    j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    j.damping = [0.5, 0.0, 0.0]  # [N m s/rad] hinge and seal
    j.frictionloss = L.door_frictionloss  # [N m]
    j.armature = 0.02
    t, wd, ht = L.door_thickness, L.door_width, L.door_height
    _box(door, "fridge_door_panel", Box((0.0, -wd, 0.0), (t, 0.0, ht)), rgba=WHITE, mass=L.door_mass)
    _handle(door, "fridge_door_handle", L.handle_standoff, -wd + L.door_handle_inset, (L.door_handle_z[0] - h[2], L.door_handle_z[1] - h[2]), L.handle_radius)


def _add_free_objects(spec: mujoco.MjSpec, L: KitchenLayout) -> None:
    cup = spec.worldbody.add_body()
    cup.name = "cup"
    cup.pos = list(L.cup_position())
    cup.quat = [math.cos(L.cup_yaw / 2), 0.0, 0.0, math.sin(L.cup_yaw / 2)]
    fj = cup.add_freejoint()
    fj.name = "cup_free"
    g = _geom(cup, "cup", mujoco.mjtGeom.mjGEOM_CYLINDER, (L.cup_radius, L.cup_height / 2), (0, 0, 0), RED, mass=L.cup_mass)
    g.friction = [1.0, 0.005, 0.0001]
    # a stripe so the cup's rotation shows in videos
    stripe = cup.add_geom()
    stripe.name = "cup_stripe"
    stripe.type = mujoco.mjtGeom.mjGEOM_BOX
    stripe.size = [0.002, 0.006, L.cup_height / 2 - 0.005]
    stripe.pos = [L.cup_radius - 0.0015, 0, 0]
    stripe.rgba = [1, 1, 1, 1]
    stripe.contype = stripe.conaffinity = 0
    stripe.mass = 0.0
    stripe.group = 1

    sp = spec.worldbody.add_body()
    sp.name = "sponge"
    sp.pos = list(L.sponge_position())
    sp.quat = [math.cos(L.sponge_yaw / 2), 0.0, 0.0, math.sin(L.sponge_yaw / 2)]
    sj = sp.add_freejoint()
    sj.name = "sponge_free"
    half = tuple(v / 2 for v in L.sponge_size)
    gs = _geom(sp, "sponge", mujoco.mjtGeom.mjGEOM_BOX, half, (0, 0, 0), YELLOW, mass=L.sponge_mass)
    gs.friction = [1.3, 0.01, 0.0002]
    # Harder contacts than MuJoCo's default (solimp dmax 0.95 -> 0.99; solmix 1000, so that a
    # contact of the sponge takes the sponge's solimp instead of the average with the hand's or the
    # table's).  Why: MuJoCo's friction is a soft constraint with no position term, so a body held
    # by friction slides at a speed proportional to its load times the regularisation
    # (1 - d)/d * A, large for a 30 g body, however hard it is squeezed.  Measured (docs/video.md,
    # the wipe clip): held by the closed left hand at 38.8 N, 170 times its weight, the sponge slid
    # down the palm at 4.4 mm/s and fell 4.3 s into a 13 s carry; with this, 0.4 mm/s.  A foam
    # sponge in a padded hand does not creep.  Only the sponge's contacts: impratio (all contacts)
    # held it too but dragged the cup as the hand let go (release 3 -> 8-10 mm).
    gs.solimp = [0.9, 0.99, 0.001, 0.5, 2.0]
    gs.solmix = 1000.0


def look_at_xyaxes(eye, target, up=(0.0, 0.0, 1.0)) -> list[float]:
    """MuJoCo camera ``xyaxes`` for a camera at ``eye`` looking at ``target`` [m, world]."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    x = np.cross(fwd, up)
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return [*x.tolist(), *y.tolist()]


def add_stage(spec: mujoco.MjSpec) -> None:
    """Floor, lights, cameras and offscreen buffer size."""
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [3.0, 3.0, 0.05]
    floor.rgba = [0.78, 0.78, 0.74, 1.0]
    floor.contype, floor.conaffinity = WORLD_CONTYPE, WORLD_CONAFFINITY
    for k, (pos, diffuse) in enumerate((((0.5, 1.5, 3.0), 0.6), ((1.5, -1.0, 3.0), 0.4))):
        light = spec.worldbody.add_light()
        light.name = f"light{k}"
        light.pos = list(pos)
        light.dir = list(-np.asarray(pos) / np.linalg.norm(pos))
        light.diffuse = [diffuse] * 3
        light.castshadow = k == 0
    for name, eye, target in (
        ("overview", (-0.75, 1.25, 1.85), (0.42, -0.08, 0.88)),  # behind the robot's left shoulder
        ("side", (0.40, 1.75, 1.45), (0.40, -0.10, 0.90)),
        ("front", (1.75, 1.05, 1.65), (0.30, 0.0, 0.95)),
        ("top", (0.35, 0.0, 2.6), (0.36, 0.0, 0.8)),
    ):
        cam = spec.worldbody.add_camera()
        cam.name = name
        cam.pos = list(eye)
        xy = look_at_xyaxes(eye, target, up=(1.0, 0.0, 0.0) if name == "top" else (0.0, 0.0, 1.0))
        cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
        cam.alt.xyaxes = xy
        cam.fovy = 50.0
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.quality.shadowsize = 2048


def add_kitchen(spec: mujoco.MjSpec, layout: KitchenLayout) -> None:
    """Add floor, table, shelf, cabinet with drawer, fridge with door, cup and sponge."""
    add_stage(spec)
    _add_table(spec, layout)
    _add_shelf(spec, layout)
    add_cabinet_and_drawer(spec, layout)
    add_door_unit(spec, layout)
    _add_free_objects(spec, layout)
