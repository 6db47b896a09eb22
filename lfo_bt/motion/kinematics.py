"""The G1's upper body as a kinematic model: joints, limits, frames, forward kinematics.

Why a module of its own: IK, timing and the MuJoCo backend must agree on one list of joint
names, one set of limits and one meaning of every frame.  This module is that agreement.

Loading.  The example-robot-data URDF ``g1_29dof_with_hand_rev_1_0.urdf`` references STL
meshes for every link; loading them takes seconds, and the IK needs none of them.  We read
the URDF text once, drop every ``<visual>`` and mesh ``<collision>``, drop the legs (the
pelvis is fixed in our scenes), and add a few *primitive* collision shapes (boxes and
cylinders sized from the meshes' bounding boxes) so placo's self-collision constraint has
something to work with.  The result is written once per process to a cache directory
(together with the ``collisions.json`` pair list placo reads) and loads in ~15 ms.

Frames (all right-handed, SI units):

* ``pelvis`` – the floating base; its world pose ``T_world_base`` comes from the scene's
  environment model (``load_environment(...).robot``) and is fixed.
* ``torso_link`` – the robot's *body frame* for postures: x forward, y the robot's left,
  z up (it moves with the 3 waist joints).
* ``{side}_hand_palm_link`` – palm frame: x along the fingers, y the palm normal (fingers
  curl toward +y), z the spread axis.  At the zero pose it has the world's orientation.
* Posture points: shoulder = origin of ``{side}_shoulder_roll_link``, elbow = origin of
  ``{side}_elbow_link``, wrist = origin of ``{side}_wrist_pitch_link`` (the wrist centre).
  Upper arm = shoulder → elbow, forearm = elbow → wrist, exactly like the Kinect segments.

Example::

    import numpy as np
    from lfo_bt.motion.kinematics import load_kinematics, CONTROLLED_JOINTS

    kin = load_kinematics()                       # fresh model, ~15 ms
    kin.set_T_world_base(T_world_base)            # 4×4, from the environment model
    kin.set_q({"right_elbow_joint": 0.5})         # by name, others untouched
    T_world_palm = kin.T_world_frame("right_hand_palm_link")
    upper_code, fore_code = kin.posture_codes("right")
"""

from __future__ import annotations

import functools
import glob
import hashlib
import json
import logging
import math
import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo_bt.model.posture import Direction, digitize

__all__ = [
    "URDF_NAME",
    "SIDES",
    "WAIST_JOINTS",
    "ARM_JOINTS",
    "HAND_JOINTS",
    "CONTROLLED_JOINTS",
    "PALM_FRAME",
    "BODY_FRAME",
    "SEGMENT_POINT_FRAMES",
    "JointLimits",
    "find_g1_urdf",
    "kinematics_urdf",
    "joint_limits",
    "limits_arrays",
    "RobotKinematics",
    "load_kinematics",
    "shared_kinematics",
    "pose_matrix",
]

log = logging.getLogger("lfo_bt.motion")

URDF_NAME = "g1_29dof_with_hand_rev_1_0.urdf"
SIDES: tuple[str, str] = ("right", "left")

WAIST_JOINTS: tuple[str, ...] = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")
#: The 7 arm joints of each side, shoulder to wrist.
ARM_JOINTS: dict[str, tuple[str, ...]] = {s: tuple(f"{s}_{j}_joint" for j in _ARM) for s in SIDES}
_HAND = ("thumb_0", "thumb_1", "thumb_2", "middle_0", "middle_1", "index_0", "index_1")
#: The 7 Dex3 finger joints of each side.  Never moved by the IK; commanded by grasp leaves.
HAND_JOINTS: dict[str, tuple[str, ...]] = {s: tuple(f"{s}_hand_{j}_joint" for j in _HAND) for s in SIDES}
#: The joints the IK and the timing layer drive: 3 waist + 7 left arm + 7 right arm.
CONTROLLED_JOINTS: tuple[str, ...] = WAIST_JOINTS + ARM_JOINTS["left"] + ARM_JOINTS["right"]

PALM_FRAME: dict[str, str] = {s: f"{s}_hand_palm_link" for s in SIDES}
BODY_FRAME = "torso_link"
#: Frames whose origins are the shoulder, elbow and wrist points of each arm.
SEGMENT_POINT_FRAMES: dict[str, tuple[str, str, str]] = {
    s: (f"{s}_shoulder_roll_link", f"{s}_elbow_link", f"{s}_wrist_pitch_link") for s in SIDES
}

# --- planning limits -----------------------------------------------------------------------
# The URDF's velocities (20–37 rad/s) are motor no-load speeds, far beyond what a position-
# controlled arm near a cup should do, and the URDF has no accelerations at all.  We plan
# with conservative caps per joint group; they are the numbers toppra and ruckig enforce.
# Accelerations: an arm link of ~1.5 kg at 0.25 m needs ~0.4 N·m extra at 4 rad/s² – far
# below the 25 N·m actuators – so tracking, not torque, is what limits; jerk ≈ 10× accel.
_GROUP_CAPS: dict[str, tuple[float, float, float]] = {
    # group: (velocity [rad/s], acceleration [rad/s²], jerk [rad/s³])
    "waist": (1.0, 2.0, 20.0),
    "arm": (2.0, 4.0, 40.0),
    "wrist": (3.0, 6.0, 60.0),
    "hand": (3.0, 10.0, 100.0),
}


def _group(joint: str) -> str:
    if joint.startswith("waist"):
        return "waist"
    if "_hand_" in joint:
        return "hand"
    if "wrist" in joint:
        return "wrist"
    return "arm"


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint as the planners use them.

    ``velocity_urdf`` keeps the URDF value for reference; ``velocity`` is the planning cap
    (the smaller of the URDF value and the group cap).
    """

    name: str
    lower: float  # [rad]
    upper: float  # [rad]
    velocity: float  # planning cap [rad/s]
    acceleration: float  # planning cap [rad/s²]
    jerk: float  # planning cap [rad/s³]
    effort: float  # URDF [N·m]
    velocity_urdf: float  # URDF [rad/s]


# --- locating and slimming the URDF ------------------------------------------------------


@functools.lru_cache(maxsize=1)
def find_g1_urdf() -> Path:
    """Path of the G1 URDF shipped by example-robot-data (installed via cmeel).

    Searched under ``sys.prefix`` and every ``site-packages`` on ``sys.path``, so it works in
    a venv, a user install or a system install.  ``LFO_BT_G1_URDF`` overrides the search.
    """
    env = os.environ.get("LFO_BT_G1_URDF")
    if env:
        p = Path(env)
        if not p.is_file():
            raise FileNotFoundError(f"LFO_BT_G1_URDF={env} is not a file")
        return p
    rel = f"cmeel.prefix/share/example-robot-data/robots/g1_description/urdf/{URDF_NAME}"
    roots = [p for p in sys.path if p and p.endswith("site-packages")]
    roots += glob.glob(os.path.join(sys.prefix, "lib", "python3*", "site-packages"))
    for root in dict.fromkeys(roots):
        p = Path(root) / rel
        if p.is_file():
            return p
    for p in glob.glob(os.path.join(sys.prefix, "**", URDF_NAME), recursive=True):
        return Path(p)
    raise FileNotFoundError(
        f"{URDF_NAME} not found under {sys.prefix} or site-packages; install example-robot-data"
    )


# Primitive collision shapes, in each link's own frame, sized from the STL bounding boxes
# (torso_link mesh: x −0.067…0.084, y ±0.107, z −0.009…0.312; arm links ~3 cm radius).
# The torso box stops below the shoulder mounts and is narrower than the mesh there, so the
# hanging upper arm (inner edge at |y| ≈ 0.112 m) clears it by ~2 cm at rest.
# (link, kind, size, xyz, rpy) – box size = full extents; cylinder size = (radius, length).
_PRIMITIVES: list[tuple[str, str, tuple[float, ...], tuple[float, float, float], tuple[float, float, float]]] = [
    ("torso_link", "box", (0.14, 0.17, 0.22), (0.01, 0.0, 0.10), (0, 0, 0)),
    ("pelvis", "box", (0.11, 0.14, 0.16), (0.0, 0.0, -0.07), (0, 0, 0)),
    ("head_link", "box", (0.13, 0.14, 0.19), (0.004, 0.0, 0.43), (0, 0, 0)),
]
_HALF_PI = math.pi / 2
for _s in SIDES:
    _PRIMITIVES += [
        (f"{_s}_shoulder_yaw_link", "cylinder", (0.033, 0.08), (0.007, 0.0, -0.065), (0, 0, 0)),
        (f"{_s}_elbow_link", "cylinder", (0.032, 0.11), (0.04, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_roll_link", "cylinder", (0.03, 0.056), (0.028, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_pitch_link", "cylinder", (0.028, 0.09), (0.023, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_yaw_link", "box", (0.06, 0.054, 0.06), (0.012, 0.0, 0.0), (0, 0, 0)),
        # palm + straight fingers
        (f"{_s}_hand_palm_link", "box", (0.12, 0.045, 0.09), (0.06, 0.0, 0.0), (0, 0, 0)),
    ]
_TRUNK = ("torso_link", "pelvis", "head_link")
_ARM_COLLIDERS = ("shoulder_yaw_link", "elbow_link", "wrist_roll_link", "wrist_pitch_link", "wrist_yaw_link", "hand_palm_link")
_FAR_COLLIDERS = ("elbow_link", "wrist_pitch_link", "wrist_yaw_link", "hand_palm_link")


def _collision_pairs() -> list[tuple[str, str]]:
    """Pairs checked for self-collision: trunk × every arm link, and arm × arm (distal parts).

    Neighbours along one chain are left out: they touch by construction.  The head's box is
    not paired with the upper arm, which passes beside it when the arm points up.
    """
    pairs = []
    for s in SIDES:
        for trunk in _TRUNK:
            for part in _ARM_COLLIDERS:
                if trunk == "head_link" and part == "shoulder_yaw_link":
                    continue
                pairs.append((trunk, f"{s}_{part}"))
    for a in _FAR_COLLIDERS:
        for b in _FAR_COLLIDERS:
            pairs.append((f"right_{a}", f"left_{b}"))
    return pairs


def _slim_urdf_text(text: str) -> str:
    """URDF text without visuals, mesh collisions and legs, plus primitive colliders."""
    root = ET.fromstring(text)
    # drop the legs: every joint/link in the subtrees of the hip-pitch joints
    children: dict[str, list[ET.Element]] = {}
    for j in root.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j)  # type: ignore[union-attr]
    doomed_links: set[str] = set()
    stack = [j for j in root.findall("joint") if j.get("name", "").endswith("hip_pitch_joint")]
    doomed_joints = set()
    while stack:
        j = stack.pop()
        doomed_joints.add(j.get("name"))
        child = j.find("child").get("link")  # type: ignore[union-attr]
        doomed_links.add(child)
        stack.extend(children.get(child, []))
    for j in list(root.findall("joint")):
        if j.get("name") in doomed_joints:
            root.remove(j)
    for link in list(root.findall("link")):
        if link.get("name") in doomed_links:
            root.remove(link)
            continue
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    links = {link.get("name"): link for link in root.findall("link")}
    for name, kind, size, xyz, rpy in _PRIMITIVES:
        col = ET.SubElement(links[name], "collision")
        ET.SubElement(col, "origin", xyz=" ".join(map(str, xyz)), rpy=" ".join(map(str, rpy)))
        geom = ET.SubElement(col, "geometry")
        if kind == "box":
            ET.SubElement(geom, "box", size=" ".join(map(str, size)))
        else:
            ET.SubElement(geom, "cylinder", radius=str(size[0]), length=str(size[1]))
    return ET.tostring(root, encoding="unicode")


@functools.lru_cache(maxsize=1)
def kinematics_urdf() -> Path:
    """The slimmed URDF (with ``collisions.json`` beside it) in a per-content cache dir.

    Written atomically once; later processes reuse it when the source and our recipe are
    unchanged (the directory name hashes both).
    """
    src = find_g1_urdf()
    text = src.read_text()
    slim = _slim_urdf_text(text)
    pairs = _collision_pairs()
    digest = hashlib.sha1((slim + json.dumps(pairs)).encode()).hexdigest()[:12]
    base = Path(os.environ.get("LFO_BT_CACHE", Path(tempfile.gettempdir()) / f"lfo_bt-{os.getuid()}"))
    out_dir = base / f"g1-kin-{digest}"
    urdf = out_dir / "g1_upper_body.urdf"
    if urdf.is_file() and (out_dir / "collisions.json").is_file():
        return urdf
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, content in (("collisions.json", json.dumps(pairs)), (urdf.name, slim)):
        fd, tmp = tempfile.mkstemp(dir=out_dir, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(content)
        os.replace(tmp, out_dir / name)
    log.debug("wrote slim G1 URDF to %s", urdf)
    return urdf


@functools.lru_cache(maxsize=1)
def _urdf_limits() -> dict[str, tuple[float, float, float, float]]:
    """(lower, upper, velocity, effort) of every revolute joint, from the original URDF."""
    root = ET.fromstring(find_g1_urdf().read_text())
    out = {}
    for j in root.findall("joint"):
        lim = j.find("limit")
        if j.get("type") == "revolute" and lim is not None:
            out[j.get("name")] = (
                float(lim.get("lower")),
                float(lim.get("upper")),
                float(lim.get("velocity")),
                float(lim.get("effort")),
            )
    return out


def joint_limits(names: Iterable[str] | None = None) -> dict[str, JointLimits]:
    """Planning limits for ``names`` (default: controlled joints + both hands)."""
    names = list(names) if names is not None else list(CONTROLLED_JOINTS) + list(HAND_JOINTS["right"]) + list(HAND_JOINTS["left"])
    urdf = _urdf_limits()
    out = {}
    for n in names:
        if n not in urdf:
            raise KeyError(f"unknown joint {n!r}; controlled joints: {', '.join(CONTROLLED_JOINTS)}")
        lo, hi, v, eff = urdf[n]
        vc, ac, jc = _GROUP_CAPS[_group(n)]
        out[n] = JointLimits(n, lo, hi, min(v, vc), ac, jc, eff, v)
    return out


def limits_arrays(names: Sequence[str] = CONTROLLED_JOINTS) -> dict[str, np.ndarray]:
    """Limits as arrays in the order of ``names``: keys lower, upper, velocity, acceleration, jerk."""
    lim = joint_limits(names)
    return {
        k: np.array([getattr(lim[n], k) for n in names])
        for k in ("lower", "upper", "velocity", "acceleration", "jerk")
    }


def pose_matrix(position: Sequence[float], quaternion_wxyz: Sequence[float] = (1.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """4×4 homogeneous transform from a position [m] and a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(c) for c in quaternion_wxyz)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n < 1e-9:
        raise ValueError("zero quaternion")
    w, x, y, z = w / n, x / n, y / n, z / n
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    T[:3, 3] = np.asarray(position, float)
    return T


# --- the model ----------------------------------------------------------------------------


class RobotKinematics:
    """A placo ``RobotWrapper`` of the G1 upper body with a fixed pelvis.

    Thin and stateful: it holds one configuration.  Create one per user (IK solver, backend
    adapter...) with :func:`load_kinematics`; :func:`shared_kinematics` is for read-only FK
    where the caller sets the whole state before every query.
    """

    def __init__(self, with_collisions: bool = True):
        import placo  # deferred: importing placo costs ~0.2 s

        flags = 0 if with_collisions else placo.Flags.ignore_collisions
        self.urdf_path = kinematics_urdf()
        self.robot = placo.RobotWrapper(str(self.urdf_path), flags)
        self.with_collisions = with_collisions
        if with_collisions:
            self.robot.load_collision_pairs(str(self.urdf_path.parent / "collisions.json"))
        self.joint_names: tuple[str, ...] = tuple(self.robot.joint_names())
        missing = set(CONTROLLED_JOINTS) - set(self.joint_names)
        if missing:
            raise RuntimeError(f"G1 model lacks joints {sorted(missing)}")
        self._frames = set(self.robot.frame_names())
        # configuration-vector offsets of the controlled joints (1-DoF revolute each)
        self._q_idx = np.array([self.robot.get_joint_offset(n) for n in CONTROLLED_JOINTS])
        self.T_world_base = np.eye(4)
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()

    # -- state --
    def set_T_world_base(self, T_world_base: np.ndarray) -> None:
        """Fix the pelvis at ``T_world_base`` (4×4, world frame)."""
        T = np.asarray(T_world_base, float)
        if T.shape != (4, 4):
            raise ValueError(f"T_world_base must be 4×4, got {T.shape}")
        self.T_world_base = T.copy()
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()

    def set_q(self, q: Mapping[str, float] | Sequence[float] | np.ndarray, names: Sequence[str] = CONTROLLED_JOINTS) -> None:
        """Set joint positions [rad]: a name→value mapping, or an array ordered as ``names``."""
        if isinstance(q, Mapping):
            items = q.items()
        else:
            arr = np.asarray(q, float).ravel()
            if arr.shape[0] != len(names):
                raise ValueError(f"expected {len(names)} joint values, got {arr.shape[0]}")
            items = zip(names, arr)
        for n, v in items:
            self.robot.set_joint(n, float(v))
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()

    def q(self, names: Sequence[str] = CONTROLLED_JOINTS) -> np.ndarray:
        """Joint positions [rad] in the order of ``names``."""
        if names is CONTROLLED_JOINTS:
            return np.array(self.robot.state.q)[self._q_idx]
        return np.array([self.robot.get_joint(n) for n in names])

    def q_dict(self, names: Sequence[str] = CONTROLLED_JOINTS) -> dict[str, float]:
        return {n: float(self.robot.get_joint(n)) for n in names}

    # -- frames --
    def check_frame(self, frame: str) -> None:
        if frame not in self._frames:
            raise KeyError(f"unknown frame {frame!r}; e.g. {', '.join(sorted(PALM_FRAME.values()))}, {BODY_FRAME}")

    def T_world_frame(self, frame: str) -> np.ndarray:
        """4×4 pose of ``frame`` in the world at the current configuration."""
        self.check_frame(frame)
        return np.array(self.robot.get_T_world_frame(frame))

    def p_world_tool(self, side: str, p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
        """World position [m] of a point fixed in the ``side`` palm frame."""
        T = self.T_world_frame(PALM_FRAME[side])
        return T[:3, :3] @ np.asarray(p_palm_tool, float) + T[:3, 3]

    def fk(self, q: Mapping[str, float] | np.ndarray, frames: Iterable[str]) -> dict[str, np.ndarray]:
        """Set ``q`` and return the world pose of each frame (convenience for tests/tools)."""
        self.set_q(q)
        return {f: self.T_world_frame(f) for f in frames}

    # -- posture --
    def segment_vectors_body(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Upper-arm and forearm vectors of ``side`` in the body frame (torso: x fwd, y left, z up) [m]."""
        sh, el, wr = (self.T_world_frame(f)[:3, 3] for f in SEGMENT_POINT_FRAMES[side])
        R_world_body = self.T_world_frame(BODY_FRAME)[:3, :3]
        return R_world_body.T @ (el - sh), R_world_body.T @ (wr - el)

    def posture_codes(self, side: str) -> tuple[Direction, Direction]:
        """The 26-direction codes (upper arm, forearm) the ``side`` arm has now."""
        up, fore = self.segment_vectors_body(side)
        return digitize(up), digitize(fore)

    def self_collision_distance(self) -> float:
        """Smallest distance between checked collision pairs [m] (negative = penetration)."""
        if not self.with_collisions:
            raise RuntimeError("model loaded without collisions")
        d = self.robot.distances()
        return float(min(x.min_distance for x in d)) if len(d) else math.inf


def load_kinematics(with_collisions: bool = True) -> RobotKinematics:
    """A fresh :class:`RobotKinematics` (its own state), from the process-cached slim URDF."""
    return RobotKinematics(with_collisions=with_collisions)


@functools.lru_cache(maxsize=1)
def shared_kinematics() -> RobotKinematics:
    """One process-wide model for quick FK queries; always set the full state before use."""
    return RobotKinematics()
