"""PC-PC (wipe): slide the held object over the surface on the demonstrated plane
trajectory while pressing along the axis with the modelled normal force.

The stroke is the demonstrated trajectory in the demonstrated plane, started at the
demonstrated origin when that is near the object (it is first slid there under the same
force) and re-anchored at the object otherwise.  The force loop is the public
:func:`lfo_bt.skills.regulated_slide`; this plugin judges what it measured.

**Clear of what stands beside the patch** (:func:`clear_stroke`): the stroke's patch is the
person's, moved onto this table; the shelf stands on the same table wherever the kitchen put
it, and the cup wherever it was set down.  The hand and the wrist along the stroke, and the
forearm along its planned joint path, are checked against the environment model's furniture
and the other objects (:func:`lfo_bt.skills.clearance.obstacles`, 2 cm clear; as near as they
already are at the start they may stay, not come nearer).  When the stroke as shown runs into
one, the first of these that clears is made, the least shifted (≤ :data:`MAX_CLEAR_SHIFT_M`,
in the plane, the object starting and ending inside its patch): the stroke as shown or
mirrored across its start line (a person wipes the free side), from the demonstrated origin
or from where the object lies, at full width, then narrower (:data:`NARROWER`).
``report.notes.wipe_cleared`` names the stroke, the shift and what it cleared; the coverage is
judged on that stroke (a narrower one is a retarget: what the table left room for).  Measured
on the kitchen variation, seeds 1–20 (before): the back of the hand, the wrist or the elbow
met the shelf with up to 93 N on seeds 1, 5, 7, 14 and 15, and the stroke stalled against it.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the object's normal contact
force on the surface, its own weight included (unlike NC-PC's press, which excludes it; the
sponge weighs 0.3 N); ``report.tasks[i].force`` gives its median over the
stroke.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS
from lfo_bt.motion.primitives import waypoint_poses
from lfo_bt.skills import (
    PALM_NORMAL,
    Check,
    DecoderContext,
    ForceRecord,
    Task,
    TaskBehaviour,
    TaskFailure,
    WorldState,
    grasp_point,
    record_force,
    regulated_slide,
)
from lfo_bt.skills.clearance import arm_points, clearing_shift, densify, depths, hand_parts, obstacles, penetration
from lfo_bt.skills.force import PATH_STEP_M, PATH_TOLERANCE_M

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
#: [m] farthest the stroke's patch is shifted to clear what stands beside it (a wipe patch
#: half a hand's length away is still the patch the person showed, on a crowded table)
MAX_CLEAR_SHIFT_M = 0.08
CLEAR_ROUNDS = 3  #: plans of the stroke checked against the obstacles at most
#: the stroke's width along its second axis, as shown and then narrower, tried in this order
#: when nothing clears it (a crowded patch is wiped as wide as it leaves room for; the report's
#: ``notes.wipe_cleared`` says which)
NARROWER = (1.0, 0.7, 0.4)
PATCH_INSET_M = 0.01  #: [m] the object starts and ends the stroke this far inside its patch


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
        shapes = {}
        for f in NARROWER:  # as shown and mirrored across the start line, then narrower along v
            t = traj2.copy()
            t[:, 1] = traj2[0, 1] + f * (traj2[:, 1] - traj2[0, 1])
            shapes[f"as shown ×{f:g}" if f < 1 else "as shown"] = t
            m = t.copy()
            m[:, 1] = 2 * traj2[0, 1] - t[:, 1]
            shapes[f"mirrored ×{f:g}" if f < 1 else "mirrored"] = m
        # each shape from the demonstrated origin, then from where the object lies (the slide to
        # the origin may itself run the hand into what stands beside the object)
        anchors = {"": here + shift, ", from the object": here} if np.linalg.norm(shift) > MIN_TRANSFER_M else {"": here}
        strokes = {k + a: np.array([s0 + (p[0] - t[0, 0]) * u + (p[1] - t[0, 1]) * v for p in t])
                   for k, t in shapes.items() for a, s0 in anchors.items()}
        stroke = strokes["as shown"]
        cleared = clear_stroke(ctx, side, obj, point, T0, strokes, u, v, obj0 - here)
        if cleared is not None:
            shape, d, what = cleared
            stroke = strokes[shape] + d
            ctx.notes.setdefault("wipe_cleared", []).append({"stroke": shape, "shift_m": [round(float(x), 4) for x in d], "from": what})
        start = stroke[0]
        demo_obj_path = stroke - here + obj0
        poses = []
        for p in ([start] if np.linalg.norm(start - here) > MIN_TRANSFER_M else []) + list(stroke):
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


def _in_plane(d2: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    d = np.array([d2[0], d2[1], 0.0])
    return float(d @ u) * u + float(d @ v) * v


def clear_stroke(ctx: DecoderContext, side: str, obj: str, point, T0: np.ndarray, strokes: dict[str, np.ndarray], u: np.ndarray,
                 v: np.ndarray, obj_of_tool: np.ndarray) -> tuple[str, np.ndarray, str] | None:
    """Which of ``strokes`` (name → tool points [m, world], the hand held at ``T0``'s
    orientation: the stroke as shown first, then its mirror image across the start line, the
    way a person wipes the free side of a crowded spot, then both narrowed along ``v``) to make,
    and the shift [m, world, in the plane of ``u`` and ``v``] that keeps the hand, the wrist and
    the forearm clear of what stands beside it, and what it clears.  The object
    (``obj_of_tool``: its offset from the tool point [m]) starts and ends the stroke inside the
    patch it lies on (the release's area).  None when nothing is in the way of the stroke as
    shown, or nothing clears it within :data:`MAX_CLEAR_SHIFT_M` (made as shown)."""
    w = ctx.world()
    info = next((o for o in ctx.environment.objects if o.name == obj and o.size is not None), None)
    o0 = np.asarray(w.objects[obj].position, float)
    bottom = float(o0[2]) - (info.size[2] / 2 if info is not None else 0.0)
    obs = obstacles(ctx.environment, w.objects, exclude=(obj,), surface_z=bottom)
    if not obs:
        return None
    handles = {a.handle_area for a in ctx.environment.articulations}
    on = [a for a in ctx.environment.areas if a.name not in handles and a.contains(o0, margin=0.02)]
    patch = min(on, key=lambda a: float(np.prod(a.size))) if on else None
    here = ctx.tool_pose(side, point)[:3, 3]
    hand = np.array([d for d, _ in hand_parts(w.palms[side], ctx.measured_tool_pose(side, point)[:3, 3], PALM_NORMAL[side][1])])
    # as near as the hand and the forearm already are (the object lies where it lies) they may
    # stay; the stroke must not take them nearer
    kin = ctx.primitives.ik.kin
    ctx.primitives.ik.sync_base()
    q_now = ctx.commanded_q()[None, :]
    arm0, arm0_r = arm_points(kin, q_now, CONTROLLED_JOINTS, side)
    kin.set_q(ctx.commanded_q(), names=CONTROLLED_JOINTS)
    allow = depths(np.vstack([here + hand, arm0]), np.concatenate([np.zeros(len(hand)), arm0_r]), obs)

    def parts(stroke: np.ndarray) -> np.ndarray:
        return (densify(np.asarray(stroke, float))[:, None, :] + hand[None, :, :]).reshape(-1, 3)

    def stays(stroke: np.ndarray, d: np.ndarray) -> bool:
        """The object's centre stays on the patch all along the stroke, and starts and ends
        (back on the start line) :data:`PATCH_INSET_M` inside it (the release's area: measured,
        a stroke from where the sponge lay at the patch's edge, made outward, left it 2 cm
        outside after the release on 5 of seeds 1–40)."""
        if patch is None:
            return True
        half = np.asarray(patch.size[:2], float) / 2
        end = stroke[-1] - float((stroke[-1] - stroke[0]) @ v) * v
        for p in densify(np.asarray(stroke, float)):
            if np.any(np.abs(patch.local(p + d + obj_of_tool)[:2]) > half):
                return False
        return all(np.all(np.abs(patch.local(p + d + obj_of_tool)[:2]) <= half - PATCH_INSET_M) for p in (stroke[0], end))

    def planned_arm(stroke: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        poses = []
        for p in stroke:
            T = T0.copy()
            T[:3, 3] = p
            poses.append(T)
        try:
            Q = ctx.plan(side, waypoint_poses([T0, *poses], step=PATH_STEP_M)[1:], point, what="wiping (clearance check)",
                         tolerance=PATH_TOLERANCE_M, move_base=False)
        except TaskFailure:
            return None
        ctx.primitives.ik.sync_base()
        out = arm_points(kin, Q, ctx.path_joints(Q), side)
        kin.set_q(ctx.commanded_q(), names=CONTROLLED_JOINTS)
        return out

    shown = next(iter(strokes))
    # only a stroke as shown that would touch something (no margin, nearer than it starts) is
    # changed: on the nominal kitchen, where the person's stroke wipes clear of the shelf, the
    # 2 cm margin alone changed every stroke (measured: 10 of 10 on the fixed stand)
    arm_shown = planned_arm(strokes[shown])
    P_shown = np.vstack([parts(strokes[shown])] + ([arm_shown[0]] if arm_shown is not None else []))
    R_shown = np.concatenate([np.zeros(len(parts(strokes[shown])))] + ([arm_shown[1]] if arm_shown is not None else []))
    touch_allow = depths(np.vstack([here + hand, arm0]), np.concatenate([np.zeros(len(hand)), arm0_r]), obs, margin=0.0)
    if penetration(P_shown, R_shown, obs, margin=0.0, allow=touch_allow)[1] is None:
        return None
    hit = penetration(parts(strokes[shown]), np.zeros(len(parts(strokes[shown]))), obs, allow=allow)[1]
    if hit is None:
        shape, shift = shown, np.zeros(3)  # the hand is clear: the forearm is checked below
    else:  # the first shape (as shown, mirrored, narrower) whose hand clears with the least shift
        options = []
        for k, st in strokes.items():
            P0 = parts(st)
            d2 = clearing_shift(P0, np.zeros(len(P0)), obs, max_shift_m=MAX_CLEAR_SHIFT_M, allow=allow)
            if d2 is not None and stays(st, _in_plane(d2, u, v)):
                narrowed = "×" in k  # the full width first, then the narrower
                options.append((float(k.split("×")[1].split(",")[0]) * -1 if narrowed else -1.0, float(np.linalg.norm(d2)), k, _in_plane(d2, u, v)))
        if not options:
            return None
        _, _, shape, shift = min(options, key=lambda o: (o[0], o[1]))
    stroke = strokes[shape]
    pts = parts(stroke)
    for _ in range(CLEAR_ROUNDS):
        poses = []
        for p in stroke + shift:
            T = T0.copy()
            T[:3, 3] = p
            poses.append(T)
        try:
            Q = ctx.plan(side, waypoint_poses([T0, *poses], step=PATH_STEP_M)[1:], point, what="wiping (clearance check)",
                         tolerance=PATH_TOLERANCE_M, move_base=False)
        except TaskFailure:
            break
        ctx.primitives.ik.sync_base()
        arm, arm_r = arm_points(kin, Q, ctx.path_joints(Q), side)
        kin.set_q(ctx.commanded_q(), names=CONTROLLED_JOINTS)
        P = np.vstack([pts + shift, arm])
        R = np.concatenate([np.zeros(len(pts)), arm_r])
        name = penetration(P, R, obs, allow=allow)[1]
        if name is None:
            break
        hit = hit or name
        more = clearing_shift(P, R, obs, max_shift_m=MAX_CLEAR_SHIFT_M, allow=allow)
        if more is None:
            break  # the forearm cannot be cleared as well: keep the hand's shift
        nxt = shift + _in_plane(more, u, v)
        if float(np.linalg.norm(nxt)) > MAX_CLEAR_SHIFT_M or not stays(stroke, nxt):
            break
        shift = nxt
    return (shape, shift, hit) if hit is not None else None


def behaviour(task: Task, context: DecoderContext) -> WipeBehaviour:
    return WipeBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """Still PC, the path covered, and the normal force in band for most of the stroke."""
    if not isinstance(outcome, WipeOutcome):
        return Check(False, "no stroke was made")
    ok = outcome.force_in_band >= IN_BAND and outcome.coverage >= COVERED
    return Check(ok, f"force within ±50 % of {outcome.target_N:.1f} N for {outcome.force_in_band:.0%} of the stroke, "
                     f"path covered {outcome.coverage:.0%}")

