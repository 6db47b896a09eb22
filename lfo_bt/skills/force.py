"""Force regulation: slide a held object over a surface while holding a normal force.

An admittance loop on the press depth: every control period the filtered contact force of the
object on the surface (:func:`lfo_bt.skills.contact.surface_force`) is compared with the target,
and the commanded depth along the press axis moves :data:`ADMITTANCE_M_PER_NS` per newton of
error per second.  The depth enters the joint targets through one joint-space direction of
"pressing deeper" computed at the middle of the path (a wipe patch is small; one direction
serves it).  What was felt comes back as a :class:`ForceTrace`, so a postcondition judges the
force that was measured, not the one that was commanded.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS
from lfo_bt.motion.primitives import waypoint_poses
from lfo_bt.motion.timing import time_parameterize
from lfo_bt.skills.contact import surface_force
from lfo_bt.skills.grasping import grasp_point

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = ["ForceTrace", "regulated_slide", "ADMITTANCE_M_PER_NS"]

ADMITTANCE_M_PER_NS = 0.004  #: admittance gain [m/(N s)]: the press depth moves this fast per newton of error
MAX_PRESS_M = 0.03  #: [m] deepest the tool is commanded below the path
MAX_LIFT_M = 0.01  #: [m] highest the tool is commanded above the path (force too high)
FORCE_FILTER = 0.3  #: low-pass weight of a new force reading per control period
PRESS_FIRST_S = 0.8  #: [s] pressing in place before the slide starts
SLIDE_SPEED = 0.5  #: share of the planner's limits while sliding under force
PATH_STEP_M = 0.01  #: [m] spacing of the path's samples
PATH_TOLERANCE_M = 0.003  #: [m] IK tolerance along the path
PRESS_PROBE_M = 0.01  #: [m] depth of the probe that gives the joint-space press direction


@dataclass(frozen=True)
class ForceTrace:
    """What a regulated slide measured, one sample per control period of the slide."""

    target_N: float
    forces_N: np.ndarray  #: filtered object–surface normal force [N]
    object_path: np.ndarray  #: (n, 3) object positions [m, world]
    duration_s: float  #: the slide's planned duration [s]

    def share_in_band(self, band: float = 0.5) -> float:
        """Share of the samples with the force within ±``band`` of the target."""
        f = self.forces_N
        return float(np.mean(np.abs(f - self.target_N) <= band * self.target_N)) if len(f) else 0.0

    @property
    def median_N(self) -> float:
        return float(np.median(self.forces_N)) if len(self.forces_N) else 0.0


def regulated_slide(ctx: DecoderContext, side: str, obj: str, poses: Sequence[np.ndarray], press_axis: Sequence[float],
                    force_N: float, progress: Callable[[str], None] = lambda m: None, label: str = "sliding",
                    squeeze: bool = True) -> ForceTrace:
    """Slide the held ``obj``'s tool point through ``poses`` (4×4, world) from where it is, pressing
    along ``press_axis`` (unit, into the surface) with ``force_N`` [N].  ``squeeze`` re-commands
    the hand closed every period (fingers stall at their torque limit on a soft object)."""
    point = grasp_point(ctx, side, obj)
    press = np.asarray(press_axis, float) / np.linalg.norm(press_axis)
    T0 = ctx.tool_pose(side, point)
    path = waypoint_poses([T0, *poses], step=PATH_STEP_M)[1:]
    Q = ctx.plan(side, path, point, what=label, tolerance=PATH_TOLERANCE_M, move_base=False)  # the admittance streams arm joints
    mid = path[len(path) // 2]
    deeper = mid.copy()
    deeper[:3, 3] += PRESS_PROBE_M * press
    q_mid = ctx.plan(side, [mid], point, what="press direction", move_base=False)[-1]
    q_deep = ctx.plan(side, [mid, deeper], point, what="press direction", move_base=False)[-1]
    D = (q_deep - q_mid) / PRESS_PROBE_M
    p = ctx.primitives
    traj = time_parameterize(Q, CONTROLLED_JOINTS, p.velocity_scale * SLIDE_SPEED, p.acceleration_scale * SLIDE_SPEED)
    ctx.planned.append((label, traj.duration, traj.duration + PRESS_FIRST_S))
    depth, f_filt = 0.0, surface_force(ctx.world(), obj)
    forces: list[float] = []
    obj_path: list[np.ndarray] = []
    t = -PRESS_FIRST_S
    while t <= traj.duration:
        w = ctx.world()
        f_filt += FORCE_FILTER * (surface_force(w, obj) - f_filt)
        depth = float(np.clip(depth + ADMITTANCE_M_PER_NS * (force_N - f_filt) * ctx.dt, -MAX_LIFT_M, MAX_PRESS_M))
        q, _ = traj.sample(max(t, 0.0))
        if squeeze:
            ctx.command_hand(side, 1.0)
        ctx.command_joints(dict(zip(CONTROLLED_JOINTS, (q + D * depth).tolist())))
        if t >= 0.0:
            forces.append(f_filt)
            obj_path.append(np.asarray(w.objects[obj].position, float))
            progress(f"{label}: {f_filt:.1f}/{force_N:.1f} N, {t / max(traj.duration, 1e-9):.0%}")
        ctx.robot.step()
        t += ctx.dt
    return ForceTrace(force_N, np.asarray(forces), np.asarray(obj_path).reshape(-1, 3), traj.duration)
