"""The Unitree G1 (29 DoF + two Dex3 hands) assembled for MuJoCo with ``mujoco.MjSpec``.

Why an assembly step at all: the package's URDF is made for kinematics, not for simulating
manipulation.  Loaded as is, MuJoCo fuses the fixed-joint links (the palm disappears into
the wrist) and drops the visuals, the legs flop, and the arm sags under position control.
So we inject a ``<mujoco><compiler .../></mujoco>`` block, fix the pelvis at standing height,
cut the legs off, put gravity compensation on every robot body, and add position actuators
with the gains measured in ``G1-NOTES.md``.

Collision: robot geoms collide with the world (furniture, objects) but never with each
other (``contype``/``conaffinity`` bits), so clearance between the arm and the torso has to
come from the IK side.  The URDF's collision meshes are replaced by capsules and boxes
sized from the meshes' bounding boxes (fingers, thumb, palm, wrist, forearm, upper arm,
trunk): primitives keep the kitchen scene fast in contact; visual meshes are kept for
rendering only.

Joint names are the URDF's, unchanged: the motion code loads the same URDF (without
meshes) into placo and the two meet on those names alone.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import mujoco
from lfo_bt.motion.kinematics import URDF_NAME, find_g1_urdf

__all__ = [
    "G1_URDF_NAME",
    "g1_description_dir",
    "g1_urdf_path",
    "build_g1_spec",
    "WAIST_JOINTS",
    "ARM_JOINTS",
    "HAND_JOINTS",
    "HAND_BODIES",
    "PALM_BODY",
    "ROBOT_CONTYPE",
    "WORLD_CONTYPE",
    "WORLD_CONAFFINITY",
    "hand_closure_targets",
]

log = logging.getLogger("lfo_bt.scenes.g1")

G1_URDF_NAME = URDF_NAME

#: Collision bits.  Robot geoms: contype 2, conaffinity 0 -> they touch the world but not
#: each other.  World geoms: contype 1, conaffinity 1|2 -> they touch each other and the robot.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 0
WORLD_CONTYPE, WORLD_CONAFFINITY = 1, 3

WAIST_JOINTS = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
ARM_JOINTS = {
    side: tuple(
        f"{side}_{j}_joint"
        for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")
    )
    for side in ("left", "right")
}
HAND_JOINTS = {
    side: tuple(
        f"{side}_hand_{j}_joint" for j in ("thumb_0", "thumb_1", "thumb_2", "middle_0", "middle_1", "index_0", "index_1")
    )
    for side in ("left", "right")
}
PALM_BODY = {side: f"{side}_hand_palm_link" for side in ("left", "right")}
#: Bodies whose contacts count as "the hand touches something" (palm, fingers, and the
#: wrist-yaw link the palm is bolted to).
HAND_BODIES = {
    side: (f"{side}_wrist_yaw_link", PALM_BODY[side])
    + tuple(j.replace("_joint", "_link") for j in HAND_JOINTS[side])
    for side in ("left", "right")
}

#: Closed-hand finger angles [rad] for the right hand; the left hand is mirrored (sign flip).
#: thumb_0 stays at 0: it only tilts the thumb's plane (G1-NOTES).  Targets past the point
#: where fingers meet the object are fine: the torque limit caps the squeeze.
_RIGHT_CLOSED = {
    "thumb_0": 0.0,
    "thumb_1": -0.9,
    "thumb_2": -1.6,
    "middle_0": 1.45,
    "middle_1": 1.6,
    "index_0": 1.45,
    "index_1": 1.6,
}


# Primitive collision shapes replacing the URDF's collision meshes, in each link's own frame
# (right side; the left side mirrors y).  Sized from the bounding boxes of the package's
# meshes (in link coordinates): mesh–box and mesh–cylinder contacts spent a third of the step
# in narrow phase during a grasp; capsules and boxes are exact, cheap and give smooth
# normals on the fingers.  (link suffix, kind, half sizes or (radius, half length), centre, axis)
_X, _Y, _Z = "x", "y", "z"
_PRIMITIVES: tuple[tuple[str, str, tuple[float, ...], tuple[float, float, float], str], ...] = (
    ("shoulder_yaw_link", "capsule", (0.037, 0.036), (0.008, -0.004, -0.041), _Z),
    ("elbow_link", "capsule", (0.033, 0.032), (0.035, -0.002, -0.008), _X),
    ("wrist_roll_link", "box", (0.028, 0.030, 0.030), (0.028, 0.0, 0.0), _X),
    ("wrist_pitch_link", "capsule", (0.0285, 0.023), (0.023, 0.0, 0.0), _X),
    ("wrist_yaw_link", "box", (0.030, 0.027, 0.030), (0.012, -0.003, 0.0), _X),
    ("hand_palm_link", "box", (0.0435, 0.021, 0.044), (0.0435, -0.0005, 0.0), _X),
    ("hand_thumb_0_link", "box", (0.0108, 0.0142, 0.0095), (-0.0007, 0.0142, 0.0), _X),
    ("hand_thumb_2_link", "capsule", (0.011, 0.0185), (0.0, 0.0225, 0.0), _Y),
    ("hand_middle_0_link", "capsule", (0.013, 0.018), (0.024, 0.001, 0.0), _X),
    ("hand_middle_1_link", "capsule", (0.011, 0.0185), (0.0225, 0.0, 0.0), _X),
    ("hand_index_0_link", "capsule", (0.013, 0.018), (0.024, 0.001, 0.0), _X),
    ("hand_index_1_link", "capsule", (0.011, 0.0185), (0.0225, 0.0, 0.0), _X),
)
_TRUNK_BOXES = (  # (link, half sizes, centre) — the torso, pelvis and head only ever brush furniture
    ("torso_link", (0.075, 0.108, 0.16), (0.0085, 0.0, 0.151)),
    ("pelvis_contour_link", (0.060, 0.068, 0.0625), (0.0017, 0.0, -0.0899)),
    ("head_link", (0.070, 0.078, 0.103), (0.0038, 0.0, 0.4277)),
)
_AXIS_QUAT = {  # rotates a capsule's local z onto the link axis
    _X: (0.7071067811865476, 0.0, 0.7071067811865476, 0.0),
    _Y: (0.7071067811865476, -0.7071067811865476, 0.0, 0.0),
    _Z: (1.0, 0.0, 0.0, 0.0),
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
    """Drop every collision mesh; add the primitive shapes above."""
    for geom in list(spec.geoms):
        if geom.contype or geom.conaffinity:
            if geom.type == mujoco.mjtGeom.mjGEOM_MESH:
                spec.delete(geom)
            else:  # the URDF's own small boxes/spheres (thumb_1, shoulder cylinders, foot balls)
                geom.contype, geom.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
                geom.group, geom.condim = 3, 4
                geom.friction = [1.0, 0.02, 0.001]
    for side, sign in (("right", 1.0), ("left", -1.0)):
        for link, kind, size, (x, y, z), axis in _PRIMITIVES:
            body = spec.body(f"{side}_{link}")
            if body is None:
                raise RuntimeError(f"G1 assembly: no body {side}_{link}")
            _collision_geom(body, kind, size, (x, sign * y, z), axis)
    for link, half, pos in _TRUNK_BOXES:
        _collision_geom(spec.body(link), "box", half, pos, _X)


@dataclass(frozen=True)
class _Gains:
    kp: float  # [Nm/rad]
    kv: float  # [Nm s/rad]
    force: float  # [Nm] symmetric torque limit
    armature: float  # [kg m^2]


def _gains(joint: str) -> _Gains | None:
    """Position-actuator gains per joint, from G1-NOTES (measured to hold a cup and pull a door)."""
    if joint.startswith("waist"):
        return _Gains(400.0, 20.0, 88.0 if "yaw" in joint else 35.0, 0.05)
    if any(k in joint for k in ("shoulder", "elbow")):
        return _Gains(200.0, 8.0, 25.0, 0.03)
    if "wrist_roll" in joint:
        return _Gains(60.0, 1.5, 5.0, 0.01)
    if "wrist" in joint:
        return _Gains(40.0, 1.5, 5.0, 0.01)
    if "thumb_0" in joint:
        return _Gains(4.0, 0.05, 2.45, 0.002)
    if "_hand_" in joint:
        return _Gains(3.0, 0.05, 1.4, 0.002)
    return None


def g1_description_dir() -> Path:
    """Folder ``g1_description`` of the installed ``example-robot-data`` (cmeel prefix), found
    where the kinematics finds the URDF (one search, one ``LFO_BT_G1_URDF`` override), so the
    meshes are read from the package, never copied into the repository."""
    return find_g1_urdf().resolve().parent.parent


def g1_urdf_path() -> Path:
    """Absolute path of the G1-with-hands URDF shipped by ``example-robot-data``."""
    return g1_description_dir() / "urdf" / G1_URDF_NAME


def _urdf_for_mujoco(urdf: Path, meshdir: Path) -> str:
    """URDF text with a ``<mujoco><compiler/></mujoco>`` block: keep visuals, keep the
    fixed-joint links (palm, head) as bodies, and find meshes by file name in ``meshdir``."""
    text = urdf.read_text()
    head_end = text.index(">", text.index("<robot")) + 1
    block = (
        f'<mujoco><compiler meshdir="{meshdir}" discardvisual="false" fusestatic="false" '
        f'strippath="true" balanceinertia="true"/></mujoco>'
    )
    return text[:head_end] + block + text[head_end:]


def _delete_subtree(spec: mujoco.MjSpec, body_name: str) -> None:
    body = spec.body(body_name)
    if body is None:
        raise KeyError(f"G1 URDF has no body {body_name!r}")
    spec.delete(body)


def build_g1_spec(
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.793),
    base_quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
    timestep: float = 0.004,
) -> mujoco.MjSpec:
    """The G1 upper body with hands as an ``MjSpec``, pelvis fixed at ``base_position`` [m, world]
    with orientation ``base_quaternion`` [w, x, y, z].

    Scenes add their furniture to ``spec.worldbody`` of the returned spec.  ``timestep`` [s]:
    4 ms kept the cup grasp stable in the feasibility run and is about twice as fast as 2 ms.
    """
    d = g1_description_dir()
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(d / "urdf" / G1_URDF_NAME, d / "meshes"))
    spec.modelname = "g1_kitchen"
    for leg in ("left_hip_pitch_link", "right_hip_pitch_link"):
        _delete_subtree(spec, leg)
    for name in ("pelvis", "left_hand_palm_link", "right_hand_palm_link", "head_link", "torso_link"):
        if spec.body(name) is None:
            raise RuntimeError(f"G1 assembly lost body {name!r}: is fusestatic still on?")

    pelvis = spec.body("pelvis")
    pelvis.pos = list(base_position)
    pelvis.quat = list(base_quaternion)

    opt = spec.option
    opt.timestep = timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.noslip_iterations = 0

    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0

    for geom in spec.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:
            geom.group = 2  # visual-only meshes
    _replace_collision_meshes(spec)
    used = {g.meshname for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in list(spec.meshes):
        if mesh.name not in used:
            spec.delete(mesh)  # leg meshes: loading them costs compile time for nothing

    for joint in spec.joints:
        g = _gains(joint.name)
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
        # the grasp point of a cup in the palm frame (G1-NOTES): useful to show and to test
        grasp = palm.add_site()
        grasp.name = f"{side}_grasp_point"
        grasp.pos = [0.085, 0.052 if side == "right" else -0.052, 0.0]
        grasp.size = [0.006, 0.006, 0.006]
        grasp.group = 4
    return spec


def hand_closure_targets(side: str, closure: float) -> dict[str, float]:
    """Finger joint targets [rad] for a hand closure in 0 (open) .. 1 (closed).

    The left hand's joint ranges are the mirror image of the right's, so its targets are the
    right's with the sign flipped.
    """
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    c = min(max(float(closure), 0.0), 1.0)
    sign = 1.0 if side == "right" else -1.0
    return {f"{side}_hand_{k}_joint": sign * c * v for k, v in _RIGHT_CLOSED.items()}
