"""A robot's upper body as a kinematic model: joints, limits, frames, forward kinematics.

Why a module of its own: IK, timing and the MuJoCo backend must agree on one list of joint
names, one set of limits and one meaning of every frame.  Those facts come from the robot's
description (:class:`lfo_bt.robot.RobotDescription`, e.g. ``robots/g1``, found through the
``lfo_bt`` entry points); this module puts them into a placo model.  It imports no robot.

The module-level names (``CONTROLLED_JOINTS``, ``ARM_JOINTS``, ``PALM_FRAME`` …) are the
*default* robot's (``lfo_bt.robot.default_robot()``), for code that plans for it; a
:class:`RobotKinematics` built for another description carries its own.

Mounts: on ``"fixed"`` the pelvis is placo's floating base, held at ``T_world_base``.  On
``"mobile"`` the robot's URDF has a root ``mount`` link held at ``T_world_base`` and three
planar joints (``base_x``, ``base_y``, ``base_yaw``, in the mount's frame) under the pelvis;
:meth:`RobotKinematics.base_q` reads them and the whole-body IK may move them.

Frames (all right-handed, SI units):

* the floating base – its world pose ``T_world_base`` comes from the scene's environment
  model (``load_environment(...).robot``);
* the body frame (G1: ``torso_link``) – the robot's frame for postures: x forward, y the
  robot's left, z up (it moves with the waist joints);
* the palm frames – x along the fingers, y the palm normal, z the spread axis;
* posture points: shoulder, elbow and wrist frames' origins.  Upper arm = shoulder → elbow,
  forearm = elbow → wrist, exactly like the Kinect segments.

Example::

    import numpy as np
    from lfo_bt.motion.kinematics import load_kinematics, CONTROLLED_JOINTS

    kin = load_kinematics()                       # fresh model of the default robot, ~15 ms
    kin.set_T_world_base(T_world_base)            # 4×4, from the environment model
    kin.set_q({"right_elbow_joint": 0.5})         # by name, others untouched
    T_world_palm = kin.T_world_frame("right_hand_palm_link")
    upper_code, fore_code = kin.posture_codes("right")
"""

from __future__ import annotations

import functools
import math
import threading
import weakref
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo_bt.model.posture import Direction, digitize
from lfo_bt.robot import RobotDescription, check_mount, default_robot

__all__ = [
    "ROBOT",
    "SIDES",
    "WAIST_JOINTS",
    "ARM_JOINTS",
    "HAND_JOINTS",
    "BASE_JOINTS",
    "CONTROLLED_JOINTS",
    "PALM_FRAME",
    "BODY_FRAME",
    "SEGMENT_POINT_FRAMES",
    "JointLimits",
    "kinematics_urdf",
    "joint_limits",
    "limits_arrays",
    "RobotKinematics",
    "load_kinematics",
    "shared_kinematics",
    "pose_matrix",
]

#: The default robot's description (resolved once, through its entry point).
ROBOT: RobotDescription = default_robot()
SIDES: tuple[str, ...] = tuple(ROBOT.sides)
WAIST_JOINTS: tuple[str, ...] = tuple(ROBOT.waist_joints)
#: The arm joints of each side, shoulder to wrist.
ARM_JOINTS: Mapping[str, tuple[str, ...]] = ROBOT.arm_joints
#: The finger joints of each side.  Never moved by the IK; commanded by grasp leaves.
HAND_JOINTS: Mapping[str, tuple[str, ...]] = ROBOT.hand_joints
#: The planar base joints of the mobile mount (x, y, yaw).
BASE_JOINTS: tuple[str, ...] = tuple(ROBOT.base_joints)
#: The joints the IK and the timing layer drive on a fixed mount: waist + left arm + right arm.
CONTROLLED_JOINTS: tuple[str, ...] = ROBOT.controlled_joints
PALM_FRAME: Mapping[str, str] = ROBOT.palm_frame
BODY_FRAME: str = ROBOT.body_frame
#: Frames whose origins are the shoulder, elbow and wrist points of each arm.
SEGMENT_POINT_FRAMES: Mapping[str, tuple[str, str, str]] = ROBOT.segment_point_frames


def kinematics_urdf(mount: str = "fixed", robot: RobotDescription = ROBOT) -> Path:
    """The robot's mesh-free URDF for ``mount`` (``collisions.json`` beside it), from its description."""
    return robot.kinematics_urdf(check_mount(mount))


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint as the planners use them.

    ``velocity_urdf`` keeps the URDF value for reference; ``velocity`` is the planning cap
    (the smaller of the URDF value and the group cap; for a base joint the walking limit).
    """

    name: str
    lower: float  # [rad] or [m]
    upper: float  # [rad] or [m]
    velocity: float  # planning cap [rad/s] or [m/s]
    acceleration: float  # planning cap [rad/s²] or [m/s²]
    jerk: float  # planning cap [rad/s³] or [m/s³]
    effort: float  # URDF [N·m] or [N]
    velocity_urdf: float  # URDF [rad/s] or [m/s]


def joint_limits(names: Iterable[str] | None = None, robot: RobotDescription = ROBOT) -> dict[str, JointLimits]:
    """Planning limits for ``names`` (default: controlled joints + both hands)."""
    names = list(names) if names is not None else list(robot.controlled_joints) + [j for s in robot.sides for j in robot.hand_joints[s]]
    urdf = robot.urdf_joint_limits()
    base = {n: k for k, n in enumerate(robot.base_joints)}
    out = {}
    for n in names:
        if n not in urdf:
            raise KeyError(f"unknown joint {n!r}; controlled joints: {', '.join(robot.controlled_joints)}; base joints: {', '.join(robot.base_joints)}")
        lo, hi, v, eff = urdf[n]
        if n in base:
            k, bl = base[n], robot.base_limits
            out[n] = JointLimits(n, lo, hi, bl.velocity[k], bl.acceleration[k], bl.jerk[k], eff, v)
            continue
        caps = robot.joint_caps[robot.joint_group(n)]
        out[n] = JointLimits(n, lo, hi, min(v, caps.velocity), caps.acceleration, caps.jerk, eff, v)
    return out


def limits_arrays(names: Sequence[str] = CONTROLLED_JOINTS, robot: RobotDescription = ROBOT) -> dict[str, np.ndarray]:
    """Limits as arrays in the order of ``names``: keys lower, upper, velocity, acceleration, jerk."""
    lim = joint_limits(names, robot)
    return {k: np.array([getattr(lim[n], k) for n in names]) for k in ("lower", "upper", "velocity", "acceleration", "jerk")}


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
    """A placo ``RobotWrapper`` of a robot's upper body, on a fixed or a mobile mount.

    Thin and stateful: it holds one configuration.  Create one per user (IK solver, backend
    adapter...) with :func:`load_kinematics`; :func:`shared_kinematics` is for read-only FK
    where the caller sets the whole state before every query.
    """

    def __init__(self, with_collisions: bool = True, robot: RobotDescription = ROBOT, mount: str = "fixed"):
        self.description = robot
        self.mount = check_mount(mount)
        self.urdf_path = robot.kinematics_urdf(mount)
        self.robot = _WRAPPERS.checkout(self.urdf_path, with_collisions)
        # back to the pool when this model is collected (placo never frees a wrapper: issue 15)
        weakref.finalize(self, _WRAPPERS.checkin, self.urdf_path, with_collisions, self.robot)
        self.with_collisions = with_collisions
        self.joint_names: tuple[str, ...] = tuple(self.robot.joint_names())
        #: the joints an IK drives besides the base: waist and arms
        self.controlled_joints: tuple[str, ...] = robot.controlled_joints
        #: the planar base joints (empty on a fixed mount)
        self.base_joints: tuple[str, ...] = tuple(robot.base_joints) if mount == "mobile" else ()
        self.sides: tuple[str, ...] = tuple(robot.sides)
        self.palm_frame = robot.palm_frame
        self.body_frame = robot.body_frame
        self.segment_point_frames = robot.segment_point_frames
        missing = (set(self.controlled_joints) | set(self.base_joints)) - set(self.joint_names)
        if missing:
            raise RuntimeError(f"{robot.name} model ({mount} mount) lacks joints {sorted(missing)}")
        self._frames = set(self.robot.frame_names())
        # configuration-vector offsets of the controlled joints (1-DoF each)
        self._q_idx = np.array([self.robot.get_joint_offset(n) for n in self.controlled_joints])
        self._base_idx = np.array([self.robot.get_joint_offset(n) for n in self.base_joints], dtype=int)
        self.T_world_base = np.eye(4)
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()
        #: QP steps the IK has taken on this model so far (benchmarks read it: steps per waypoint)
        self.ik_qp_steps = 0

    # -- state --
    def set_T_world_base(self, T_world_base: np.ndarray) -> None:
        """Fix the floating base (the pelvis; on a mobile mount the ``mount`` link) at
        ``T_world_base`` (4×4, world frame)."""
        T = np.asarray(T_world_base, float)
        if T.shape != (4, 4):
            raise ValueError(f"T_world_base must be 4×4, got {T.shape}")
        self.T_world_base = T.copy()
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()

    def set_q(self, q: Mapping[str, float] | Sequence[float] | np.ndarray, names: Sequence[str] | None = None) -> None:
        """Set joint positions [rad, m]: a name→value mapping, or an array ordered as ``names``
        (default: the controlled joints)."""
        if isinstance(q, Mapping):
            items = q.items()
        else:
            names = self.controlled_joints if names is None else names
            arr = np.asarray(q, float).ravel()
            if arr.shape[0] != len(names):
                raise ValueError(f"expected {len(names)} joint values, got {arr.shape[0]}")
            items = zip(names, arr)
        for n, v in items:
            self.robot.set_joint(n, float(v))
        self.robot.set_T_world_fbase(self.T_world_base)
        self.robot.update_kinematics()

    def q(self, names: Sequence[str] | None = None) -> np.ndarray:
        """Joint positions [rad] in the order of ``names`` (default: the controlled joints)."""
        if names is None or names is self.controlled_joints or names is CONTROLLED_JOINTS:
            return np.array(self.robot.state.q)[self._q_idx]
        return np.array([self.robot.get_joint(n) for n in names])

    def base_q(self) -> np.ndarray:
        """The planar base (x [m], y [m], yaw [rad]) in the mount's frame; empty when fixed."""
        return np.array(self.robot.state.q)[self._base_idx]

    def set_base_q(self, xyyaw: Sequence[float]) -> None:
        """Put the planar base at (x [m], y [m], yaw [rad]) in the mount's frame."""
        if not self.base_joints:
            raise RuntimeError("a fixed mount has no base joints")
        self.set_q(dict(zip(self.base_joints, map(float, xyyaw))))

    def T_world_pelvis(self) -> np.ndarray:
        """Where the pelvis is now: the floating base, moved by the planar base if mobile."""
        if not self.base_joints:
            return self.T_world_base.copy()
        x, y, yaw = self.base_q()
        T = np.eye(4)
        c, s = math.cos(yaw), math.sin(yaw)
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        T[:3, 3] = (x, y, 0.0)
        return self.T_world_base @ T

    # -- frames --
    def check_frame(self, frame: str) -> None:
        if frame not in self._frames:
            raise KeyError(f"unknown frame {frame!r}; e.g. {', '.join(sorted(self.palm_frame.values()))}, {self.body_frame}")

    def T_world_frame(self, frame: str) -> np.ndarray:
        """4×4 pose of ``frame`` in the world at the current configuration."""
        self.check_frame(frame)
        return np.array(self.robot.get_T_world_frame(frame))

    def p_world_tool(self, side: str, p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
        """World position [m] of a point fixed in the ``side`` palm frame."""
        T = self.T_world_frame(self.palm_frame[side])
        return T[:3, :3] @ np.asarray(p_palm_tool, float) + T[:3, 3]

    # -- posture --
    def segment_vectors_body(self, side: str, frames: Callable[[str], np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Upper-arm and forearm vectors of ``side`` in the body frame (x fwd, y left, z up) [m]
        (``frames``: frame name → world pose already read at the current configuration, e.g. an
        :class:`lfo_bt.motion.ik_tasks.FrameCache`)."""
        T = self.T_world_frame if frames is None else frames
        sh, el, wr = (T(f)[:3, 3] for f in self.segment_point_frames[side])
        R_world_body = T(self.body_frame)[:3, :3]
        return R_world_body.T @ (el - sh), R_world_body.T @ (wr - el)

    def posture_codes(self, side: str, frames: Callable[[str], np.ndarray] | None = None) -> tuple[Direction, Direction]:
        """The 26-direction codes (upper arm, forearm) the ``side`` arm has now."""
        up, fore = self.segment_vectors_body(side, frames)
        return digitize(up), digitize(fore)

    def known_self_collision_distance(self) -> float | None:
        """:meth:`self_collision_distance` if it was already measured at this configuration, else None."""
        memo = getattr(self, "_collision_memo", None)
        if memo is not None and memo[0] == np.asarray(self.robot.state.q).tobytes():
            return memo[1]
        return None

    def self_collision_distance(self) -> float:
        """Smallest distance between checked collision pairs [m] (negative = penetration)."""
        if not self.with_collisions:
            raise RuntimeError("model loaded without collisions")
        key = np.asarray(self.robot.state.q).tobytes()
        memo = getattr(self, "_collision_memo", None)
        if memo is not None and memo[0] == key:
            return memo[1]  # the same configuration: an IK solve asks twice (its best try, its result)
        d = self.robot.distances()  # every checked pair (~3 ms): a third of a path waypoint's IK time
        out = float(min(x.min_distance for x in d)) if len(d) else math.inf
        self._collision_memo = (key, out)
        return out


class _WrapperPool:
    """The placo ``RobotWrapper`` objects of this process, reused.

    Why: placo (0.10) never frees the native model behind a ``RobotWrapper`` — 2.1 MB (fixed
    mount) to 2.6 MB (mobile) stay resident per wrapper after it is collected — so a worker
    that builds a model per episode grows without bound (issue 15's soak).  A wrapper handed
    back here is handed out again with its initial state: neutral configuration, zero
    velocities, the URDF's joint limits.  Velocity limits are the IK's to set (it sets all of
    them for every solve).  Thread-safe; at most as many wrappers exist as were ever in use
    at the same time.
    """

    def __init__(self) -> None:
        self._free: dict[tuple[str, bool], list] = {}
        self._initial: dict[int, tuple[np.ndarray, dict[str, tuple[float, float]]]] = {}
        self._lock = threading.Lock()
        self.created = 0  #: wrappers built so far (a test reads it)

    def checkout(self, urdf_path: Path, with_collisions: bool):
        key = (str(urdf_path), bool(with_collisions))
        with self._lock:
            free = self._free.get(key)
            w = free.pop() if free else None
        if w is None:
            import placo  # deferred: importing placo costs ~0.2 s

            flags = 0 if with_collisions else placo.Flags.ignore_collisions
            w = placo.RobotWrapper(str(urdf_path), flags)
            if with_collisions:
                w.load_collision_pairs(str(Path(urdf_path).parent / "collisions.json"))
            limits = {n: tuple(map(float, w.get_joint_limits(n))) for n in w.joint_names()}
            with self._lock:
                self._initial[id(w)] = (np.array(w.state.q), limits)
                self.created += 1
            return w
        q0, limits = self._initial[id(w)]
        w.state.q = q0.copy()
        w.state.qd = np.zeros_like(np.asarray(w.state.qd))
        w.state.qdd = np.zeros_like(np.asarray(w.state.qdd))
        for n, (lo, hi) in limits.items():
            w.set_joint_limits(n, lo, hi)
        return w

    def checkin(self, urdf_path: Path, with_collisions: bool, wrapper) -> None:
        with self._lock:
            self._free.setdefault((str(urdf_path), bool(with_collisions)), []).append(wrapper)


_WRAPPERS = _WrapperPool()


def load_kinematics(with_collisions: bool = True, robot: RobotDescription = ROBOT, mount: str = "fixed") -> RobotKinematics:
    """A fresh :class:`RobotKinematics` (its own state, initial configuration), from the
    process-cached slim URDF; its placo model is reused from the process's pool."""
    return RobotKinematics(with_collisions=with_collisions, robot=robot, mount=mount)


@functools.lru_cache(maxsize=None)
def shared_kinematics(mount: str = "fixed") -> RobotKinematics:
    """One process-wide model (of the default robot) per mount for quick FK queries; always
    set the full state before use."""
    return RobotKinematics(mount=mount)
