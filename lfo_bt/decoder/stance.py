"""The stance step of an operation on a walking robot: choose where to stand, walk there.

Runs before an operation's grasp on a mobile mount (the tree builder adds it).  It gathers
the tool points the operation needs from the world as it is now and from the task model —
the grasp (the object where it stands, or the handle where it is), every demonstrated
waypoint and stroke point, the release area — asks :func:`lfo_bt.motion.stance.choose_stance`
for the cheapest base pose from which all of them are reachable, and walks there with a
ruckig-timed base motion streamed as locomotion velocity commands.  The arm holds its pose
while walking.  ``notes["stances"]`` in the report says where it stood and why.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.bridge import LockStep
from lfo_bt.errors import TaskFailure
from lfo_bt.motion.primitives import rotation_about
from lfo_bt.motion.ik_posture import posture_directions
from lfo_bt.motion.posture_stance import arm_geometry, posture_mismatch_m, posture_point, posture_stance
from lfo_bt.motion.stance import GraspZone, choose_stance, walk_plan
from lfo_bt.skills.grasping import HAND_TURN, HANDLE_APPROACH_M, grasp_plan, grasp_point

__all__ = ["StanceBehaviour", "operation_points"]

#: After the walk the base settles this long before the grasp starts [s].
SETTLE_S = 0.3
#: Walking is done at this share of the walking limits (a robot among furniture).
WALK_SPEED = 0.8


def operation_points(ctx: Any, op: Any) -> tuple[str, list[np.ndarray], tuple[float, float, float]]:
    """(hand, what the tool must reach — world points, or for a door or drawer the hand's 4×4
    poses on its handle (:func:`articulation_poses`) —, the tool point) for operation ``op``, now."""
    grasp, *middle, release = op.tasks
    side, obj = grasp.skill.hand, grasp.skill.object
    if ctx.is_articulation(obj):
        pts = articulation_poses(ctx, side, obj, middle)
    else:
        pts = [np.asarray(ctx.world().objects[obj].position, float)]
    for t in middle:
        sk = t.skill
        if getattr(sk, "frame", "world") != "world":
            continue
        pts += [np.asarray(p, float) for p in getattr(sk, "waypoints", [])]
        origin = getattr(sk, "origin", None)
        if origin is not None and getattr(sk, "plane_axes", None) is not None:  # a stroke in a plane
            u, v = (np.asarray(a, float) for a in sk.plane_axes)
            pts += [np.asarray(origin, float) + a * u + b * v for a, b in sk.trajectory]
    if not ctx.is_articulation(obj):
        area = ctx.environment.area(release.skill.location)
        if release.skill.location != grasp.skill.location:
            c = np.asarray(area.center, float)
            c[2] = area.center[2] - area.size[2] / 2 + 0.05  # a held object's centre above the surface
            pts.append(c)
    return side, pts, grasp_point(ctx, side, obj)


#: Where a free object is grasped well, in the robot's floor-plan frame [m] (x forward, y
#: left of the pelvis): in front of the hand's shoulder and a little toward the midline,
#: measured by ``benchmarks/bench_grasp_zone.py`` (the kitchen's cup on a grid of places, the
#: robot where it stands: nearer the trunk or farther out the approach knocks it over or
#: the lift slips).  The right hand's mirrors the left's.
GRASP_ZONE = {"left": GraspZone((0.27, 0.03), (0.04, 0.05)), "right": GraspZone((0.27, -0.03), (0.04, 0.05))}
#: Areas whose floor is below the pelvis by less than this stand for furniture the robot
#: cannot stand in (a table's top, a cabinet's drawer) [m].
FURNITURE_ABOVE_PELVIS_M = 0.10


def furniture_footprints(env: Any, kin: Any) -> list[np.ndarray]:
    """Floor-plan polygons [m, world] of the furniture a stance keeps the body out of: the
    footprints of the areas that lie on a surface below the pelvis' height (+10 cm), handles
    excepted.  The environment model names areas, not furniture: an area on a table covers
    the table's top, a drawer's inside most of its cabinet — an approximation."""
    handles = {a.handle_area for a in env.articulations}
    z_pelvis = float(kin.T_world_pelvis()[2, 3])
    out = []
    for a in env.areas:
        if a.name in handles or a.center[2] - a.size[2] / 2 > z_pelvis + FURNITURE_ABOVE_PELVIS_M:
            continue
        out.append(a.footprint())
    return out


def taught_stances(ctx: Any, index: int, kin: Any) -> list[np.ndarray]:
    """Where the model was taught to stand for operation ``index``: the mount's pose moved with
    the furniture the operation acts on (:mod:`lfo_bt.decoder.site`) [mount frame: x, y, yaw].
    A door's arc or a drawer's pull written for a robot at the mount is reachable, as shown,
    from where that robot stands relative to the door; empty when the furniture did not move."""
    motion = getattr(ctx, "site_motions", {}).get(index)
    if motion is None:
        return []
    R, o = kin.T_world_base[:3, :3], kin.T_world_base[:3, 3]
    moved = motion.point(o)
    xy = (R.T @ (moved - o))[:2]
    return [np.array([xy[0], xy[1], motion.yaw])]


#: The door's arc is checked every this angle [rad] ...
ARC_STEP_RAD = math.radians(10.0)
#: ... up to this much of the demonstrated sweep [rad]: a door opened 60° is open (RV-RV's
#: purpose), and the rest of a wider swing is executed as far as it goes (retargeted).  Why
#: not all of it: the check reaches each pose on its own, not as one path, and a stance that
#: reached a 100° arc point by point stood where the arc's path stopped at 57°, short of the
#: 60° the robot reached from its own place (the 110° door of tests/test_reach.py).
ARC_CHECK_MAX_RAD = math.radians(60.0)


def articulation_poses(ctx: Any, side: str, name: str, tasks: Any) -> list[np.ndarray]:
    """The hand's tool poses on the handle of ``name`` [4×4, world]: the grasp, then where the
    operation's door or drawer tasks carry it as demonstrated (within the joint's range) —
    the door's arc every 10°, the hand turned with it as :func:`turn_handle` turns it, or the
    drawer's end."""
    return [T for T, _, _ in articulation_poses_tagged(ctx, side, name, tasks)]


def articulation_poses_tagged(ctx: Any, side: str, name: str, tasks: Any) -> list[tuple[np.ndarray, Any, float]]:
    """:func:`articulation_poses`, each with the task whose motion reaches it (None: the
    approach and the grasp) and the share of that task's demonstrated motion done there (0..1)."""
    art = ctx.environment.articulation(name)
    a, o = np.asarray(art.axis, float), np.asarray(art.anchor, float)
    value = ctx.world().articulations[name].value
    plan = grasp_plan(ctx, side, name)
    T0 = plan.T_goal
    lo, hi = art.range
    T_pre = T0.copy()
    T_pre[:3, 3] -= HANDLE_APPROACH_M * np.asarray(plan.approach, float)
    # the approach's pre-pose too: a stance that reached the bar but not the pose 16 cm back
    # from it along the fingers failed "to pre-pose" (the drawer, kitchen variation seeds 9, 16)
    out: list[tuple[np.ndarray, Any, float]] = [(T_pre, None, 0.9), (T0, None, 1.0)]
    v = value
    for t in tasks:
        sk = t.skill
        if art.kind == "revolute" and hasattr(sk, "angle") and hasattr(sk, "hinge_axis"):
            sign = 1.0 if float(np.asarray(sk.hinge_axis, float) @ a) >= 0 else -1.0
            sweep = math.copysign(min(abs(float(sk.angle)), ARC_CHECK_MAX_RAD), float(sk.angle))
            v1 = float(np.clip(v + sign * sweep, lo, hi))
            n = max(1, int(math.ceil(abs(v1 - v) / ARC_STEP_RAD)))
            for k in range(1, n + 1):
                d = v + (v1 - v) * k / n - value
                T = T0.copy()
                T[:3, 3] = o + rotation_about(a, d) @ (T0[:3, 3] - o)
                T[:3, :3] = rotation_about(a, HAND_TURN * d) @ T0[:3, :3]
                out.append((T, t, (abs(v1 - v) * k / n) / max(abs(float(sk.angle)), 1e-9)))
            v = v1
        elif art.kind == "prismatic" and hasattr(sk, "distance") and hasattr(sk, "axis"):
            sign = 1.0 if float(np.asarray(sk.axis, float) @ a) >= 0 else -1.0
            v1 = float(np.clip(v + sign * float(sk.distance), lo, hi))
            T = T0.copy()
            T[:3, 3] += a * (v1 - value)
            out.append((T, t, 1.0))
            v = v1
    return out


def _directions(task: Any, side: str, share: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The demonstrated (upper arm, forearm) unit directions of ``task`` at ``share`` of its
    segment, smoothed on the sphere as the IK's targets are; None without a posture."""
    posture = getattr(task, "posture", None)
    if posture is None or not posture.frames:
        return None
    t0 = task.t_start if task.t_start is not None else posture.frames[0].t
    t1 = task.t_end if task.t_end is not None else posture.frames[-1].t
    t = [t0 + min(max(share, 0.0), 1.0) * (t1 - t0)]
    return (posture_directions(posture, f"{side}_upper_arm", t)[0], posture_directions(posture, f"{side}_forearm", t)[0])


def operation_posture_points(ctx: Any, op: Any, side: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The operation's key tool points, each with the posture the person showed there (issue
    14): the grasp with the grasp task's posture at its end; a door's arc or a drawer's pull
    with its task's posture at the share of the motion done; a free object's waypoints and
    stroke points with their task's at the share of its path; the release area with the
    release's at its end.  Points of tasks without a posture are left out."""
    grasp, *middle, release = op.tasks
    obj = grasp.skill.object
    tagged: list[tuple[np.ndarray, Any, float]] = []
    if ctx.is_articulation(obj):
        tagged = [(T, grasp if t is None else t, share) for T, t, share in articulation_poses_tagged(ctx, side, obj, middle)]
    else:
        tagged.append((np.asarray(ctx.world().objects[obj].position, float), grasp, 1.0))
        for t in middle:
            sk = t.skill
            if getattr(sk, "frame", "world") != "world":
                continue
            wps = [np.asarray(p, float) for p in getattr(sk, "waypoints", [])]
            tagged += [(p, t, (i + 1) / len(wps)) for i, p in enumerate(wps)]
            origin = getattr(sk, "origin", None)
            if origin is not None and getattr(sk, "plane_axes", None) is not None:
                u, v = (np.asarray(a, float) for a in sk.plane_axes)
                tr = list(sk.trajectory)
                tagged += [(np.asarray(origin, float) + a * u + b * v, t, (i + 1) / len(tr)) for i, (a, b) in enumerate(tr)]
        if release.skill.location != grasp.skill.location:
            area = ctx.environment.area(release.skill.location)
            c = np.asarray(area.center, float)
            c[2] = area.center[2] - area.size[2] / 2 + 0.05
            tagged.append((c, release, 1.0))
    out = []
    for p, task, share in tagged:
        d = _directions(task, side, share)
        if d is not None:
            out.append((p, d[0], d[1]))
    return out


class StanceBehaviour(TaskBehaviour):
    """Choose a stance for one operation and walk there (a no-op on a fixed mount)."""

    def __init__(self, operation: Any, context: Any, index: int):
        super().__init__(operation, context, name="stance")
        self.index = index

    def initialise(self) -> None:
        """Start the script; not a task of the model, so no posture is watched."""
        self.feedback_message = ""
        self.outcome = None
        self._ls = LockStep(self.run, self.name)
        self.context.running = self._ls

    def run(self) -> None:
        ctx = self.context
        prims = ctx.primitives
        if prims.mount != "mobile":
            return
        ik = prims.ik
        ik.set_q(dict(zip(ik.kin.controlled_joints, ctx.commanded_q())))
        side, pts, tool = operation_points(ctx, self.task)
        self.progress(f"choosing a stance for {len(pts)} points")
        free_object = not ctx.is_articulation(self.task.tasks[0].skill.object)
        taught = taught_stances(ctx, self.index, ik.kin)
        keep_out = furniture_footprints(ctx.environment, ik.kin)
        zone = GRASP_ZONE[side] if free_object else None
        choice = choose_stance(ik.kin, side, pts, tool, keep_out=keep_out, zone=zone, taught=taught)
        b0 = ik.kin.base_q()
        note = {"operation": self.index, "from": b0.round(3).tolist(), "to": choice.base_q.round(3).tolist(),
                "source": choice.source, "candidates": choice.candidates_tried}
        # issue 14: where the demonstrated codes put the torso relative to the operation's key
        # points, and how far the chosen stance is from it — reported, not walked to: taking it
        # (tried on branch posture8, when the arm takes >= 15 points more of the codes there) broke
        # 4 of 10 drawer grasps on the kitchen variation ("drawer not pinched", bench_run seeds
        # 1-10) and one fridge release; see docs/posture.md
        shown = operation_posture_points(ctx, self.task, side) if ctx.posture_weight > 0 else []
        geo = arm_geometry(ik.kin, side)
        ppts = [posture_point(geo, p, tool, u, f) for p, u, f in shown]
        fit = posture_stance(ik.kin, side, ppts, geo)
        if fit is not None:
            note["posture"] = {"stance": fit.base_q.round(3).tolist(), "points": len(ppts), "misfit_m": round(fit.xy_misfit_m, 3),
                               "height_mismatch_m": round(fit.z_mismatch_m, 3),
                               "mismatch_chosen_m": round(posture_mismatch_m(ik.kin, side, ppts, choice.base_q, geo), 3)}
        ctx.notes.setdefault("stances", []).append(note)
        if not choice.feasible:
            raise TaskFailure(f"no stance reaches the whole operation (tried {choice.candidates_tried}; closest misses by "
                              f"{max(choice.residuals_m) * 100:.1f} cm)")
        step = math.hypot(*(choice.base_q - b0)[:2])
        if choice.source == "here":
            return
        traj = walk_plan(b0, choice.base_q, ik.kin.base_joints, WALK_SPEED)
        note["walk_s"] = round(traj.duration, 2)
        n = int(math.ceil(traj.duration / ctx.dt))
        for k in range(1, n + 1):
            q, dq = traj.sample(k * ctx.dt)
            prims.command_base(q, dq)
            self.progress(f"walking {step * 100:.0f} cm, {k * ctx.dt:.1f}/{traj.duration:.1f} s")
            ctx.robot.step()
        prims.stop_base()
        ctx.robot.wait(SETTLE_S)
        ik.sync_base()
