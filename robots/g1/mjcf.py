"""The G1 (29 DoF + two Dex3 hands) assembled for MuJoCo with ``mujoco.MjSpec``.

Why an assembly step at all: the package's URDF is made for kinematics, not for simulating
manipulation.  Loaded as is, MuJoCo fuses the fixed-joint links (the palm disappears into
the wrist) and drops the visuals, the legs flop, and the arm sags under position control.
So we inject a ``<mujoco><compiler .../></mujoco>`` block, cut the legs off, put gravity
compensation on every robot body, and add position actuators with the gains of
:mod:`robots.g1.joints` (measured: ``robots/g1/NOTES.md``).

Mounts: ``"fixed"`` holds the pelvis at the mount pose (a stand); ``"mobile"`` gives the
pelvis three joints — ``base_x``, ``base_y`` (slides along the mount's x and y) and
``base_yaw`` (hinge about z) — with force-limited position actuators: the honest model of a
walking G1 whose legs are not simulated (``docs/mobile-base.md``).

Collision: robot geoms collide with the world (furniture, objects) but never with each
other (see :mod:`robots.g1.collision`); visual meshes are kept for rendering only.
"""

from __future__ import annotations

import mujoco

from lfo_bt.robot import check_mount
from robots.g1.collision import ROBOT_CONAFFINITY, ROBOT_CONTYPE, SIM_PRIMITIVES, SIM_TRUNK_BOXES
from robots.g1.joints import BASE_GAINS, BASE_JOINTS, BASE_LIMITS, GRASP_POINTS, PALM_BODY, STANDING_PELVIS_HEIGHT_M, URDF_NAME, actuator_gains
from robots.g1.urdf import g1_description_dir, urdf_for_mujoco

__all__ = ["build_g1_spec", "DEFAULT_TIMESTEP_S"]

#: 4 ms kept the cup grasp stable in the feasibility run and is about twice as fast as 2 ms.
DEFAULT_TIMESTEP_S = 0.004

_AXIS_QUAT = {  # rotates a capsule's local z onto the link axis
    "x": (0.7071067811865476, 0.0, 0.7071067811865476, 0.0),
    "y": (0.7071067811865476, -0.7071067811865476, 0.0, 0.0),
    "z": (1.0, 0.0, 0.0, 0.0),
}


def _collision_geom(body: mujoco.MjsBody, kind: str, size, pos, axis: str) -> None:
    g = body.add_geom()
    g.name = f"{body.name}_collision"
    if kind == "box":
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = list(size)
    else:
        g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        g.size = [size[0], size[1], 0.0]
        g.quat = list(_AXIS_QUAT[axis])
    g.pos = list(pos)
    g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
    g.group = 3
    g.condim = 4  # torsional friction helps hold a cup upright
    g.friction = [1.0, 0.02, 0.001]
    g.rgba = [0.6, 0.6, 0.7, 0.3]
    g.mass = 0.0  # inertia comes from the URDF's <inertial>
    g.density = 0.0


def _replace_collision_meshes(spec: mujoco.MjSpec) -> None:
    """Drop every collision mesh; add the primitive shapes of :mod:`robots.g1.collision`."""
    for geom in list(spec.geoms):
        if geom.contype or geom.conaffinity:
            if geom.type == mujoco.mjtGeom.mjGEOM_MESH:
                spec.delete(geom)
            else:  # the URDF's own small boxes/spheres (thumb_1, shoulder cylinders, foot balls)
                geom.contype, geom.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
                geom.group, geom.condim = 3, 4
                geom.friction = [1.0, 0.02, 0.001]
    for side, sign in (("right", 1.0), ("left", -1.0)):
        for link, kind, size, (x, y, z), axis in SIM_PRIMITIVES:
            body = spec.body(f"{side}_{link}")
            if body is None:
                raise RuntimeError(f"G1 assembly: no body {side}_{link}")
            _collision_geom(body, kind, size, (x, sign * y, z), axis)
    for link, half, pos in SIM_TRUNK_BOXES:
        _collision_geom(spec.body(link), "box", half, pos, "x")


def _delete_subtree(spec: mujoco.MjSpec, body_name: str) -> None:
    body = spec.body(body_name)
    if body is None:
        raise KeyError(f"G1 URDF has no body {body_name!r}")
    spec.delete(body)


def _add_planar_base(spec: mujoco.MjSpec, pelvis: mujoco.MjsBody) -> None:
    """Slide x, slide y, hinge z on the pelvis (in that order: the slides stay along the
    mount's axes whatever the yaw), each with a force-limited position actuator."""
    for k, (name, axis) in enumerate(zip(BASE_JOINTS, ((1, 0, 0), (0, 1, 0), (0, 0, 1)))):
        j = pelvis.add_joint()
        j.name = name
        j.type = mujoco.mjtJoint.mjJNT_SLIDE if k < 2 else mujoco.mjtJoint.mjJNT_HINGE
        j.axis = list(axis)
        j.range = list(BASE_LIMITS.position[k])
        j.limited = mujoco.mjtLimited.mjLIMITED_TRUE


def build_g1_spec(
    base_position: tuple[float, float, float] = (0.0, 0.0, STANDING_PELVIS_HEIGHT_M),
    base_quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
    timestep: float = DEFAULT_TIMESTEP_S,
    mount: str = "fixed",
    visuals: bool = True,
) -> mujoco.MjSpec:
    """The G1 upper body with hands as an ``MjSpec``, pelvis at ``base_position`` [m, world]
    with orientation ``base_quaternion`` [w, x, y, z] — held there (``mount="fixed"``) or on a
    planar base starting there (``mount="mobile"``).

    Scenes add their furniture to ``spec.worldbody`` of the returned spec.

    ``visuals=False`` leaves out the visual meshes, the robot's look and nothing else (its
    collision shapes are primitives, its inertia the URDF's): loading and compiling them is
    nearly all of a scene's compile time (~1.7 s of ~1.7 s), which a run that renders nothing
    need not pay.
    """
    check_mount(mount)
    d = g1_description_dir()
    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(d / "urdf" / URDF_NAME, d / "meshes"))
    spec.modelname = "g1_kitchen"
    for leg in ("left_hip_pitch_link", "right_hip_pitch_link"):
        _delete_subtree(spec, leg)
    for name in ("pelvis", "left_hand_palm_link", "right_hand_palm_link", "head_link", "torso_link"):
        if spec.body(name) is None:
            raise RuntimeError(f"G1 assembly lost body {name!r}: is fusestatic still on?")

    pelvis = spec.body("pelvis")
    pelvis.pos = list(base_position)
    pelvis.quat = list(base_quaternion)
    if mount == "mobile":
        _add_planar_base(spec, pelvis)

    opt = spec.option
    opt.timestep = timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.noslip_iterations = 0

    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0  # without it the arm sags under position control (NOTES)

    for geom in list(spec.geoms):
        if geom.contype == 0 and geom.conaffinity == 0:
            if not visuals and geom.type == mujoco.mjtGeom.mjGEOM_MESH:
                spec.delete(geom)
            else:
                geom.group = 2  # visual-only meshes
    _replace_collision_meshes(spec)
    used = {g.meshname for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in list(spec.meshes):
        if mesh.name not in used:
            spec.delete(mesh)  # leg meshes (and, without visuals, all): loading them costs compile time for nothing

    for joint in spec.joints:
        g = BASE_GAINS.get(joint.name) or actuator_gains(joint.name)
        if g is None:
            raise RuntimeError(f"no gains for G1 joint {joint.name!r}")
        joint.armature = g.armature
        act = spec.add_actuator()
        act.name = joint.name.replace("_joint", "")
        act.target = joint.name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=g.kp, kv=g.kv)
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = list(joint.range)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-g.force, g.force]

    for side in ("left", "right"):
        palm = spec.body(PALM_BODY[side])
        site = palm.add_site()
        site.name = f"{side}_palm"
        site.size = [0.005, 0.005, 0.005]
        site.group = 4
        grasp = palm.add_site()  # the cup's grasp point: useful to show and to test
        grasp.name = f"{side}_grasp_point"
        grasp.pos = list(GRASP_POINTS["cup"][side])
        grasp.size = [0.006, 0.006, 0.006]
        grasp.group = 4
    return spec
