"""PC-PC (wipe): slide the held object over the surface on the demonstrated plane
trajectory while pressing along the axis with the modelled normal force.

The stroke is the demonstrated trajectory in the demonstrated plane, started at the
demonstrated origin when that is near the object (it is first slid there under the same
force) and re-anchored at the object otherwise.  The force loop is the public
:func:`lfo_bt.skills.regulated_slide`; this plugin judges what it measured.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the object's normal contact
force on the surface, its own weight included (unlike NC-PC's press, which excludes it; the
sponge weighs 0.3 N); ``report.tasks[i].force`` gives its median over the
stroke.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo_bt.skills import (
    Check,
    DecoderContext,
    ForceRecord,
    Task,
    TaskBehaviour,
    WorldState,
    grasp_point,
    record_force,
    regulated_slide,
)

#: Share of the stroke that must be pressed within ±50 % of the modelled force.
IN_BAND = 0.8
FORCE_BAND = 0.5  #: ± share of the modelled force that counts as in band
COVERED = 0.8  #: share of the demonstrated path the object must pass within :data:`COVER_RADIUS_M` of
COVER_RADIUS_M = 0.02
MAX_TRANSFER_M = 0.10  #: [m] farthest the held object is slid (pressed) to the demonstrated start of the stroke
MIN_TRANSFER_M = 0.005  #: [m] a nearer start is not slid to first
BACK_MIN_M = 0.01  #: [m] a stroke ending nearer its start line than this is not slid back
BACK_SPEED = 0.5  #: share of the planner's limits sliding back to the start line
DENSIFY_STEP_M = 0.005  #: [m] spacing of the demonstrated path's samples when judging coverage


@dataclass(frozen=True)
class WipeOutcome:
    """What the stroke measured."""

    target_N: float
    force_in_band: float  #: share of the stroke's control periods with the force in band
    force_median_N: float
    coverage: float  #: share of the demonstrated path the object passed within 2 cm of
    stroke_s: float


def _densify(points: np.ndarray, step: float = DENSIFY_STEP_M) -> np.ndarray:
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out += [a + (b - a) * k / n for k in range(1, n + 1)]
    return np.asarray(out)


class WipeBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, skill = self.context, self.task.skill
        side = ctx.active_hand
        obj = ctx.held_object(side)
        force_N = ctx.force(skill)
        point = grasp_point(ctx, side, obj)
        u, v = (np.asarray(a, float) for a in skill.plane_axes)
        traj2 = np.asarray(skill.trajectory, float)
        T0 = ctx.tool_pose(side, point)
        here = T0[:3, 3]
        obj0 = np.asarray(ctx.world().objects[obj].position, float)
        to_origin = np.asarray(skill.origin, float) - obj0
        shift = float(to_origin @ u) * u + float(to_origin @ v) * v
        if np.linalg.norm(shift) > MAX_TRANSFER_M:  # a far origin (another table): re-anchor at the object
            shift = np.zeros(3)
        start = here + shift
        stroke = np.array([start + (p[0] - traj2[0, 0]) * u + (p[1] - traj2[0, 1]) * v for p in traj2])
        demo_obj_path = stroke - here + obj0
        poses = []
        for p in ([start] if np.linalg.norm(shift) > MIN_TRANSFER_M else []) + list(stroke):
            T = T0.copy()
            T[:3, 3] = p
            poses.append(T)
        trace = regulated_slide(ctx, side, obj, poses, skill.axis, force_N, self.progress, label="wiping")
        # back along the plane's second axis to the line the stroke started on, still in
        # contact: the hand lets go there, away from what stands beyond the patch (the shelf
        # by the sponge left no room to take the hand off it)
        T_end = ctx.tool_pose(side, point)
        back = -float((T_end[:3, 3] - start) @ v) * v
        if np.linalg.norm(back) > BACK_MIN_M:
            T_back = T_end.copy()
            T_back[:3, 3] += back
            ctx.move(side, [T_back], point, "back to the stroke's start line", speed=BACK_SPEED, tolerance=0.005)
        P = trace.object_path[:, :2]
        cover = [float(np.min(np.linalg.norm(P - q[:2], axis=1))) <= COVER_RADIUS_M for q in _densify(demo_obj_path)] if len(P) else []
        self.outcome = WipeOutcome(force_N, trace.share_in_band(FORCE_BAND), trace.median_N,
                                   float(np.mean(cover)) if cover else 0.0, trace.duration_s)
        # report.tasks[i].force: the regulated normal force (the sponge's weight included), its median
        record_force(ctx, self.task, ForceRecord("normal force of the object on the surface (its weight included), median over the stroke",
                                                 float(skill.force), force_N, trace.median_N, within=trace.share_in_band(FORCE_BAND) >= IN_BAND))
        ctx.notes["wipe"] = {"target_N": force_N, "force_in_band": self.outcome.force_in_band,
                             "force_median_N": self.outcome.force_median_N, "coverage": self.outcome.coverage,
                             "stroke_s": self.outcome.stroke_s}


def behaviour(task: Task, context: DecoderContext) -> WipeBehaviour:
    return WipeBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """Still PC, the path covered, and the normal force in band for most of the stroke."""
    if not isinstance(outcome, WipeOutcome):
        return Check(False, "no stroke was made")
    ok = outcome.force_in_band >= IN_BAND and outcome.coverage >= COVERED
    return Check(ok, f"force within ±50 % of {outcome.target_N:.1f} N for {outcome.force_in_band:.0%} of the stroke, "
                     f"path covered {outcome.coverage:.0%}")
