"""What the engine needs to know about a robot, and how it finds one.

Why a description object: the kinematics, the IK, the timing layer and a simulator
assembly must agree on one list of joint names, one set of limits and one meaning of every
frame.  Those facts belong to the robot, not to the engine: a robot package (``robots/g1``)
fills a :class:`RobotDescription` and registers it through the ``lfo_bt`` entry-point group
(hook ``lfo_bt_register_robots``).  The engine imports no concrete robot.

Mounts: ``"fixed"`` bolts the pelvis to the world (a stand); ``"mobile"`` puts it on a planar
base — three joints ``base_x``, ``base_y`` (slides, m) and ``base_yaw`` (hinge, rad) under
the pelvis — the honest model of a walking robot whose locomotion controller takes planar
velocity commands (see ``docs/mobile-base.md``).
"""

from __future__ import annotations

import functools
import importlib.metadata as md
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lfo_bt.errors import UnknownPlugin

__all__ = [
    "MOUNTS",
    "DEFAULT_ROBOT",
    "JointCaps",
    "BaseLimits",
    "RobotDescription",
    "default_robot",
    "get_robot",
]

#: How a robot stands in the scene.
MOUNTS: tuple[str, ...] = ("mobile", "fixed")
#: The robot used when none is named (``LFO_BT_ROBOT`` overrides).
DEFAULT_ROBOT = "g1"


@dataclass(frozen=True)
class JointCaps:
    """Planning caps of one joint group: velocity [rad/s], acceleration [rad/s²], jerk [rad/s³]."""

    velocity: float
    acceleration: float
    jerk: float


@dataclass(frozen=True)
class BaseLimits:
    """The planar base's walking limits, per base joint (x, y in m/…, yaw in rad/…).

    ``force`` is what the base actuators may push with [N or N·m]: small enough that a pull
    on a door can push the robot back.
    """

    velocity: tuple[float, float, float]  # [m/s, m/s, rad/s]
    acceleration: tuple[float, float, float]  # [m/s², m/s², rad/s²]
    jerk: tuple[float, float, float]  # [m/s³, m/s³, rad/s³]
    force: tuple[float, float, float]  # [N, N, N·m]
    position: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]  # range about the start [m, m, rad]


@dataclass(frozen=True)
class RobotDescription:
    """The facts about one robot that the engine uses.

    Joint and frame names are the robot's URDF names.  ``kinematics_urdf(mount)`` returns
    the path of a mesh-free URDF for the IK (with ``collisions.json`` beside it; the mobile
    mount's URDF carries the planar base joints); ``urdf_joint_limits()`` maps every
    revolute/prismatic joint to (lower, upper, velocity, effort).
    """

    name: str
    sides: tuple[str, ...]
    waist_joints: tuple[str, ...]
    arm_joints: Mapping[str, tuple[str, ...]]
    hand_joints: Mapping[str, tuple[str, ...]]
    base_joints: tuple[str, ...]  # the planar base of the mobile mount: x, y, yaw
    palm_frame: Mapping[str, str]
    body_frame: str  # the posture frame: x forward, y left, z up
    #: per side: frames whose origins are the shoulder, elbow and wrist points
    segment_point_frames: Mapping[str, tuple[str, str, str]]
    #: per side: the links carrying the upper arm's and the forearm's distal end
    segment_task_frames: Mapping[str, tuple[str, str]]
    #: named tool points in each palm frame [m], e.g. "cup", "bar"
    grasp_points: Mapping[str, Mapping[str, tuple[float, float, float]]]
    palm_normal: Mapping[str, tuple[float, float, float]]  # direction the fingers curl toward
    joint_caps: Mapping[str, JointCaps]  # by group name
    joint_group: Callable[[str], str]  # joint name -> group name in ``joint_caps``
    base_limits: BaseLimits
    #: canonical arm seeds for IK restarts, right arm (shoulder pitch, roll, yaw, elbow) [rad]
    ik_restart_seeds: tuple[tuple[float, float, float, float], ...]
    kinematics_urdf: Callable[[str], Path]
    urdf_joint_limits: Callable[[], Mapping[str, tuple[float, float, float, float]]]
    notes: Path | None = None  # where the robot's measured facts are written down
    extra: Mapping[str, object] = field(default_factory=dict)

    @property
    def controlled_joints(self) -> tuple[str, ...]:
        """The joints the IK and the timing layer drive on a fixed mount: waist, left arm, right arm."""
        out = tuple(self.waist_joints)
        for s in ("left", "right") if set(self.sides) == {"left", "right"} else self.sides:
            out += tuple(self.arm_joints[s])
        return out

    def mounted_joints(self, mount: str) -> tuple[str, ...]:
        """The joints the whole-body IK may move on ``mount``: the base's first when mobile."""
        check_mount(mount)
        return (self.base_joints if mount == "mobile" else ()) + self.controlled_joints


def check_mount(mount: str) -> str:
    if mount not in MOUNTS:
        raise UnknownPlugin("mount", mount, list(MOUNTS))
    return mount


def _from_entry_point(name: str) -> RobotDescription | None:
    """Load the entry point called ``name`` alone and ask it for its robots.

    Only that one entry point is imported (not every plugin): the kinematics resolves its
    robot at import time, and loading the task plugins from there would import the engine
    into itself.
    """
    found: dict[str, RobotDescription] = {}
    for ep in md.entry_points(group="lfo_bt", name=name):
        mod = ep.load()
        hook = getattr(mod, "lfo_bt_register_robots", None)
        if hook is not None:
            hook(lambda desc: found.setdefault(desc.name, desc))
    return found.get(name)


@functools.lru_cache(maxsize=None)
def get_robot(name: str) -> RobotDescription:
    """The robot description registered as ``name`` (entry point of that name in ``lfo_bt``)."""
    desc = _from_entry_point(name)
    if desc is None:
        from lfo_bt.plugins import get_registry  # every plugin: a robot registered under another entry name

        reg = get_registry()
        if name in reg.robots:
            return reg.robots[name]
        raise UnknownPlugin("robot", name, list(reg.robots))
    return desc


def default_robot() -> RobotDescription:
    """The robot the engine plans for when none is named: ``LFO_BT_ROBOT`` or :data:`DEFAULT_ROBOT`."""
    return get_robot(os.environ.get("LFO_BT_ROBOT", DEFAULT_ROBOT))
