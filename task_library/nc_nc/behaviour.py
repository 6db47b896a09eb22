"""NC-NC (carry): the demonstrated waypoints, re-anchored to where the object really is.

**Upright while carried.**  A held object that starts upright is watched every control
period of the carry.  The first time it tilts past :data:`CARRY_TILT_NOTE_DEG` (the release's
"upright" rule) ``notes.carry_tilt`` records how far, when, where and how far along the path,
and the largest tilt of the carry, so a report shows where a cup turned in the hand, not only
the release's "not on the shelf".  It does not stop the carry: measured on the kitchen
variation (seeds 1–40), 8 cups turned 15–30° in the hand while carried (MuJoCo's friction
creep), and the place pressed most of them upright again; stopped at 15° all 8 failed, stopped
at 30° 5 (2 of them carries that succeed unwatched).  Keeping a small cup upright in the hand is
not solved here (seed 20: the smallest cup, 35°, fell when let go).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo_bt.skills import Check, DecoderContext, Task, TaskBehaviour, WorldState, PALM_NORMAL, clear_surfaces, grasp_point, hand_parts

#: The tool point must end within this distance of the last (re-anchored) waypoint [m].
END_TOLERANCE_M = 0.03
CARRY_SPEED = 0.8  #: share of the planner's limits while carrying
CARRY_TOLERANCE_M = 0.006  #: [m] IK position tolerance along the carry (free space)
CARRY_STEP_M = 0.01  #: [m] spacing of the carry path's samples
#: [rad] largest joint step between the carry's samples as it is timed: larger steps are
#: split by joint-space interpolation.  Why: the IK's first sample takes the demonstrated
#: posture, and that re-shapes the arm in one leap from how it grasped (measured on the
#: kitchen's cup: 1.2 rad of wrist yaw and elbow, every seed, 1 cm from the start).  Timed as
#: one sample step beside 1-cm steps, the leap gave toppra's spline a knot it crawled
#: through: the whole carry took 3-5 times its lower bound (19.6 s for 3.9 s on seed 4).  The
#: held cup creeps down a closed Dex3 hand at ~0.8 mm/s, so that carry slid it 1.6 cm, past
#: the index finger's reach to its rim: the cup turned 10° in the hand, the place pressed it
#: on its edge and the release moved it 18 mm (issue 12).
CARRY_JOINT_STEP_RAD = 0.05
#: [deg] a held object that started upright and tilts past this while carried is noted (the
#: release's upright rule, task_library/release UPRIGHT_DEG)
CARRY_TILT_NOTE_DEG = 15.0


@dataclass(frozen=True)
class CarryOutcome:
    """Where the carry aimed its tool point: the last re-anchored waypoint [m, world]."""

    goal: tuple[float, float, float]


def reanchored(waypoints: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Shift the path horizontally so it starts at ``start``, the shift fading out along the
    path so it still ends where it was shown (the release location did not move with the
    object).  Heights stay as demonstrated: they clear the furniture."""
    W = np.asarray(waypoints, float)
    seg = np.linalg.norm(np.diff(W, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)]) / max(float(seg.sum()), 1e-9)
    shift = np.zeros(3)
    shift[:2] = np.asarray(start)[:2] - W[0, :2]
    return np.vstack([start, W + (1.0 - s)[:, None] * shift[None, :]])


class CarryBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, side = self.context, self.context.active_hand
        obj = ctx.held_object(side)
        point = grasp_point(ctx, side, obj)
        T0 = ctx.tool_pose(side, point)
        W = reanchored(np.asarray(self.task.skill.waypoints), T0[:3, 3])
        # over this kitchen's surfaces the held object keeps clear (lfo_bt.skills.clearance)
        info = next((o for o in ctx.environment.objects if o.name == obj and o.size is not None), None)
        if info is not None:
            w = ctx.world()
            below = info.size[2] / 2 + float(T0[2, 3] - w.objects[obj].position[2])  # the object's bottom under the tool point
            parts = [((0.0, 0.0, -below), max(info.size[0], info.size[1]) / 2), *hand_parts(w.palms[side], T0[:3, 3], PALM_NORMAL[side][1])]
            W, raised = clear_surfaces(W, ctx.environment, parts)
            if raised > 0.002:
                ctx.notes.setdefault("carry_raised_m", []).append(round(raised, 3))
        poses = []
        for p in W[1:]:
            T = T0.copy()
            T[:3, 3] = p
            poses.append(T)
        self.outcome = CarryOutcome(tuple(float(x) for x in W[-1]))
        self.progress(f"carry {obj} ({len(poses)} waypoints)")
        what = f"carry {obj}"
        Q = ctx.plan_move(side, poses, point, what, step=CARRY_STEP_M, orientation="upright", tolerance=CARRY_TOLERANCE_M, task=self.task)
        ctx.execute(split_leaps(Q, CARRY_JOINT_STEP_RAD), what, guard=upright_guard(ctx, obj, W), speed=CARRY_SPEED)


def upright_guard(ctx: DecoderContext, obj: str, W: np.ndarray):
    """A watch on the carry of ``obj`` along the path ``W`` [m, world], in the form of a guard
    that never stops it: notes the first tilt past :data:`CARRY_TILT_NOTE_DEG` and the largest
    (None for an object that did not start upright)."""
    w0 = ctx.world()
    if obj not in w0.objects or math.degrees(w0.objects[obj].tilt) >= CARRY_TILT_NOTE_DEG:
        return None
    total = float(np.linalg.norm(np.diff(W, axis=0), axis=1).sum())
    start = np.asarray(w0.objects[obj].position, float)
    noted: dict = {}

    def guard(w: WorldState) -> str | None:
        pose = w.objects.get(obj)
        if pose is None:
            return None
        tilt = math.degrees(pose.tilt)
        if tilt <= CARRY_TILT_NOTE_DEG:
            return None
        p = np.asarray(pose.position, float)
        along = float(np.linalg.norm(p[:2] - start[:2]))
        if not noted:
            noted.update(object=obj, tilt_deg=round(tilt, 1), at=[round(float(x), 3) for x in p], along_m=round(along, 3),
                         path_m=round(total, 3), t=round(float(w.time), 3))
            ctx.notes.setdefault("carry_tilt", []).append(noted)
        noted["max_tilt_deg"] = round(max(tilt, noted.get("max_tilt_deg", 0.0)), 1)
        return None

    return guard


def split_leaps(Q: np.ndarray, max_step_rad: float) -> np.ndarray:
    """The joint path ``Q`` (N × joints) with every step larger than ``max_step_rad`` in any
    joint split into equal joint-space steps (the samples themselves are kept)."""
    out = [Q[0]]
    for a, b in zip(Q[:-1], Q[1:]):
        n = int(np.ceil(float(np.max(np.abs(b - a))) / max_step_rad))
        for k in range(1, max(n, 1)):
            out.append(a + (b - a) * (k / n))
        out.append(b)
    return np.vstack(out)


def behaviour(task: Task, context: DecoderContext) -> CarryBehaviour:
    return CarryBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """Still NC and at the end of the path: the tool point reached the last waypoint."""
    side = context.active_hand
    obj = context.held_object(side)
    if not isinstance(outcome, CarryOutcome) or obj is None:
        return Check(False, "carry did not run")
    p = context.measured_tool_pose(side, grasp_point(context, side, obj))[:3, 3]
    err = float(np.linalg.norm(p - np.asarray(outcome.goal)))
    return Check(err < END_TOLERANCE_M, f"{err * 100:.1f} cm from the last waypoint")
