"""The placo tasks of the whole-body IK, one class per kind of target.

Each wraps the placo task(s) it adds to a ``KinematicsSolver`` and re-aims them after every
QP step (:meth:`update`): placo's tasks are linearized at the current configuration, and
targets that depend on it (a tool point off the palm origin, a segment direction relative
to the torso, a grasp's free directions) are recomputed there.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.motion.ik_targets import HandResidual, HandTarget, PostureTarget, rotation_angle
from lfo_bt.motion.kinematics import RobotKinematics

__all__ = ["FrameCache", "SegmentAxisTask", "HandTask", "hand_residual", "cross", "rotation_between", "basis_with_third"]


class FrameCache:
    """World poses of frames at one configuration, each read from placo once.

    Why: every QP step re-aims each task, and the tasks of one problem read the same frames
    (the body frame for every segment task, the elbow for both segments of an arm); a read
    through :meth:`RobotKinematics.T_world_frame` checks the name and copies each time.
    Valid until the configuration changes: make a new one after every step.  The poses are
    shared: read them, never write into them."""

    __slots__ = ("_get", "_poses")

    def __init__(self, kin: RobotKinematics):
        self._get = kin.robot.get_T_world_frame
        self._poses: dict[str, np.ndarray] = {}

    def __call__(self, frame: str) -> np.ndarray:
        T = self._poses.get(frame)
        if T is None:
            T = self._poses[frame] = np.array(self._get(frame))
        return T


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3-vector cross product (np.cross costs ~30 µs of axis handling per call here).

    On Python floats: the same IEEE products and differences as on numpy scalars, at a
    fifth of the cost (each ``a[1]`` of an array is a numpy scalar object)."""
    a0, a1, a2 = a.tolist() if isinstance(a, np.ndarray) else a
    b0, b1, b2 = b.tolist() if isinstance(b, np.ndarray) else b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _norm(v: np.ndarray) -> float:
    """``np.linalg.norm`` of a 3-vector, bit for bit (it is ``sqrt(v.dot(v))`` there too), without
    its argument handling (~4 µs a call)."""
    return math.sqrt(v.dot(v))


_I3 = np.eye(3)
_I3.setflags(write=False)
_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    v0, v1, v2 = cross(a, b).tolist()
    c = float(a @ b)
    if c < -1.0 + 1e-9:  # opposite: half-turn about any axis normal to a
        n = cross(a, _X if abs(a[0]) < 0.9 else _Y)
        n /= np.linalg.norm(n)
        return 2.0 * np.outer(n, n) - np.eye(3)
    K = np.array([[0.0, -v2, v1], [v2, 0.0, -v0], [-v1, v0, 0.0]])
    return _I3 + K + K @ K / (1.0 + c)


#: [rad] an axis target closer than this to the palm axis is turned this far aside
AXIS_NUDGE_RAD = 1e-6


def axis_off_exact(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``target``, or — when the palm axis ``current`` lies on its line, within
    :data:`AXIS_NUDGE_RAD` — ``target`` turned twice that aside.

    Why: placo's axis-align task is singular where the two axes coincide.  When the target
    axis was read from the palm itself (a held cup's axis at the start of its carry), their
    dot product rounds to 1 + 2e-16 and the QP returns "NaN in the QP solution" (cup seed 480
    failed its carry at the first waypoint).  Two microradians are far below any tolerance
    and keep the error defined."""
    v = cross(current, target)
    if float(v @ v) > AXIS_NUDGE_RAD**2:
        return target
    helper = np.array([1.0, 0.0, 0.0]) if abs(target[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    n = cross(target, helper)
    n /= np.linalg.norm(n)
    out = target + 2.0 * AXIS_NUDGE_RAD * n
    return out / np.linalg.norm(out)


def basis_with_third(axis: np.ndarray) -> np.ndarray:
    """Rows: two unit vectors normal to ``axis``, then ``axis`` (an orthonormal basis)."""
    e1 = cross(axis, _X if abs(axis[0]) < 0.9 else _Y)
    e1 /= _norm(e1)
    return np.array([e1, cross(axis, e1), axis])


def hand_residual(kin: RobotKinematics, t: HandTarget, frames: FrameCache | None = None) -> HandResidual:
    """How far the tool point and palm are from the nearest pose ``t`` allows (``frames``:
    poses already read at the current configuration)."""
    T = kin.T_world_frame(kin.palm_frame[t.side]) if frames is None else frames(kin.palm_frame[t.side])
    p_tool = T[:3, :3] @ np.asarray(t.p_palm_tool) + T[:3, 3]
    pos_err = _norm(p_tool - t.nearest_position(p_tool))
    if t.orientation == "full":
        ori = rotation_angle(t.nearest_rotation(T[:3, :3]).T @ T[:3, :3])
    elif t.orientation == "axis":
        a = T[:3, :3] @ t.axis_palm  # type: ignore[operator]
        ori = math.acos(max(-1.0, min(1.0, float(a @ t.axis_world))))  # type: ignore[operator]
    else:
        ori = 0.0
    return HandResidual(pos_err, ori, p_tool)


class SegmentAxisTask:
    """Points one arm segment along a direction *relative to the torso* (the body frame).

    A placo relative-orientation task between the body frame and the segment's link,
    masked to the two rotation components normal to the segment (its twist stays free),
    re-aimed every step at the smallest rotation that turns the segment onto the target
    direction.  Being relative, its Jacobian sees that turning the waist (or the base)
    turns arm and target alike – a world-frame axis-align task instead let the QP lean the
    torso to "help" the posture (measured: the waist ran to its ±0.52 rad limits on a
    simple approach).
    """

    def __init__(self, solver, kin: RobotKinematics, target: PostureTarget, which: int, weight: float, pole_offset_deg: float,
                 frames: FrameCache | None = None):
        side = target.side
        self.kin = kin
        pts = kin.segment_point_frames[side]
        self.a, self.b = pts[which], pts[which + 1]
        self.frame = kin.description.segment_task_frames[side][which]
        self.d_body = target.direction_body(which, pole_offset_deg)
        self.task = solver.add_relative_orientation_task(kin.body_frame, self.frame, np.eye(3))
        self.task.mask.set_axises("xy", "custom")
        self.name = f"{side}_{'upper_arm' if which == 0 else 'forearm'}_posture"
        self.weight = weight
        self.task.configure(self.name, "soft", weight)
        for f in (kin.body_frame, self.a, self.b, self.frame):
            kin.check_frame(f)
        self._on = True
        self.update(frames)
        self._on = weight != 0.0

    def scale(self, factor: float) -> None:
        on = self.weight * factor != 0.0
        if on and not self._on:
            self._on = True
            self.update()  # not re-aimed while its weight was 0
        self._on = on
        self.task.configure(self.name, "soft", self.weight * factor)

    def update(self, frames: FrameCache | None = None) -> None:
        """Re-aim at the current configuration (``frames``: poses already read there); a task
        at weight 0 adds nothing to the QP and is re-aimed when its weight comes back."""
        if not self._on:
            return
        f = FrameCache(self.kin) if frames is None else frames
        R_body_world = f(self.kin.body_frame)[:3, :3].T
        pa, pb = f(self.a)[:3, 3], f(self.b)[:3, 3]
        seg = R_body_world @ (pb - pa)
        seg /= _norm(seg)
        R_body_link = R_body_world @ f(self.frame)[:3, :3]
        self.task.R_a_b = rotation_between(seg, self.d_body) @ R_body_link
        self.task.mask.R_custom_world = basis_with_third(seg)


class HandTask:
    """The placo tasks of one hand target; re-aims the palm so the *tool point* hits the
    nearest pose the target's free directions allow."""

    def __init__(self, solver, kin: RobotKinematics, t: HandTarget, frames: FrameCache | None = None):
        self.kin, self.t = kin, t
        self.palm = kin.palm_frame[t.side]
        self.tool = np.asarray(t.p_palm_tool)
        self.axis = None
        self.pos = None
        self.frame_task = None
        #: whether the target moves with the configuration (a tool point off the palm origin
        #: under a position task, or a grasp's free directions); a fixed one is set once
        self.moving = t.orientation != "full" or t.roll_axis_palm is not None or t.slide_axis_world is not None
        self._scale = 1.0
        if t.orientation == "full":
            self.frame_task = solver.add_frame_task(self.palm, np.eye(4))
            self.frame_task.configure(f"{t.side}_hand", "soft", t.position_weight, t.orientation_weight)
        else:
            self.pos = solver.add_position_task(self.palm, t.position_world.copy())
            self.pos.configure(f"{t.side}_hand_position", "soft", t.position_weight)
            if t.orientation == "axis":
                self.axis = solver.add_axisalign_task(self.palm, t.axis_palm, t.axis_world)
                self.axis.configure(f"{t.side}_hand_axis", "soft", t.orientation_weight)
        self._aim(frames)

    def configure(self, priority: str, scale: float = 1.0) -> None:
        """Switch between soft (weights × ``scale``) and hard (exact, in the QP's equalities)."""
        t = self.t
        if scale != 0.0 and self._scale == 0.0 and self.moving:
            self._aim()  # not re-aimed while its weight was 0
        self._scale = scale
        if self.frame_task is not None:
            self.frame_task.configure(f"{t.side}_hand", priority, t.position_weight * scale, t.orientation_weight * scale)
        else:
            self.pos.configure(f"{t.side}_hand_position", priority, t.position_weight * scale)
            if self.axis is not None:
                self.axis.configure(f"{t.side}_hand_axis", priority, t.orientation_weight * scale)

    def update(self, frames: FrameCache | None = None) -> None:
        """Re-aim at the current configuration when the target moves with it (``frames``:
        poses already read there)."""
        if self.moving and self._scale != 0.0:  # at weight 0 it adds nothing to the QP
            self._aim(frames)

    def _aim(self, frames: FrameCache | None = None) -> None:
        t = self.t
        T_palm = self.kin.T_world_frame(self.palm) if frames is None else frames(self.palm)
        p_tool = T_palm[:3, :3] @ self.tool + T_palm[:3, 3]
        p_goal = t.nearest_position(p_tool)
        if self.frame_task is not None:
            R = t.nearest_rotation(T_palm[:3, :3])
            T = np.eye(4)
            T[:3, :3] = R
            T[:3, 3] = p_goal - R @ self.tool
            self.frame_task.T_world_frame = T
        else:
            self.pos.target_world = p_goal - T_palm[:3, :3] @ self.tool
            if self.axis is not None:
                self.axis.targetAxis_world = axis_off_exact(T_palm[:3, :3] @ t.axis_palm, t.axis_world)
