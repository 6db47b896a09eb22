"""The decoder behaviour of ``push`` and its postcondition.

An open-hand push, written against :mod:`lfo_bt.skills` only:

1. open the hand; the palm faces the push direction, the spread axis up, the fingers
   across it (for the right hand pushing left: the side-grasp orientation, fingers forward);
2. reach a point behind the object (:data:`BEHIND_M` back from contact, via a point above
   it, so the hand never sweeps through the object), low on it (:data:`PUSH_HEIGHT_M` above
   its surface: below a cup's centre of mass, the fingers clear the surface);
3. push straight through contact along the direction, slowly; a guard reads the object's
   position every control period and stops the hand when the object has moved the
   demonstrated distance (the *measured* displacement, not the hand's travel);
4. back off along −direction — the palm only ever pushed, so moving it away frees it
   without touching the object again — then rise.

The outcome (:class:`PushOutcome`) carries where the object started, the target, and how
far it moved; the postcondition judges the object's final position against the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo_bt.skills import (
    PALM_NORMAL,
    Check,
    DecoderContext,
    Task,
    TaskBehaviour,
    TaskFailure,
    WorldState,
    line_poses,
)

BEHIND_M = 0.06  #: [m] the palm starts this far behind its contact with the object
ABOVE_M = 0.08  #: [m] the point behind the object is reached from this much above it
PUSH_HEIGHT_M = 0.048  #: [m] the palm centre's height above the surface (a side grasp's, on a cup): the thumb and lowest finger clear it
OVERTRAVEL_M = 0.08  #: [m] the planned push goes this much past the target; the guard stops it
STOP_LEAD_M = 0.004  #: [m] stop this short of the distance: the arm lags its targets and the hand coasts on
PUSH_SPEED = 0.4  #: share of the planner's limits while pushing
BACK_OFF_M = 0.05  #: [m] after the push, back along −direction ...
RISE_M = 0.06  #: ... then up
PUSH_STEP_M = 0.005  #: [m] spacing of the push path's samples
#: Where the pushed object's centre is at contact, in the palm frame [m]: along the open
#: fingers' middle, a cup's radius plus the palm's half thickness off its face (the y sign is
#: the palm normal's).  Measured on the G1's Dex3: contact at 4.8 cm from the palm origin.
CONTACT_ALONG_M = 0.085
CONTACT_OFF_M = 0.05
#: The idle hand is in the way when its palm is this close (horizontally) to the object's
#: path and lower than this above the surface [m]: it is lifted by IDLE_LIFT_M first.
IDLE_CLEARANCE_M = 0.16
IDLE_HEIGHT_M = 0.25
IDLE_LIFT_M = 0.12

TARGET_TOLERANCE_M = 0.02  #: [m] the object must end this close to its target
UPRIGHT_DEG = 15.0  #: [deg] and stand this upright
AT_REST = 0.05  #: [m/s]


@dataclass(frozen=True)
class PushOutcome:
    """What the push measured [m, world]: the object's start, the target (start + distance ·
    direction), its position when the hand stopped and after the hand backed off."""

    start: tuple[float, float, float]
    target: tuple[float, float, float]
    stopped: tuple[float, float, float]
    after_retreat: tuple[float, float, float]
    moved_m: float  #: displacement along the direction when the hand stopped
    retreat_displacement_m: float  #: how far backing off moved the object


def palm_facing(side: str, direction: np.ndarray, position: np.ndarray) -> np.ndarray:
    """4×4 palm pose whose palm normal points along ``direction`` (horizontal), spread axis
    up, at ``position``: the palm's face pushes along ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    y = float(PALM_NORMAL[side][1]) * direction  # the palm frame's y axis is ± the normal
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    T[:3, 3] = position
    return T


def _vec(p) -> tuple[float, float, float]:
    return (float(p[0]), float(p[1]), float(p[2]))


class PushBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, obj = s.hand, s.object
        if ctx.held_object(side) is not None:
            raise TaskFailure(f"push: the {side} hand holds {ctx.held_object(side)}; a push needs an open hand")
        d = np.array([s.direction[0], s.direction[1], 0.0])
        d /= np.linalg.norm(d)
        area = ctx.environment.area(s.location)
        surface_z = area.center[2] - area.size[2] / 2
        start = np.asarray(ctx.world().objects[obj].position, float)
        target = start + s.distance * d
        point = (CONTACT_ALONG_M, CONTACT_OFF_M * float(PALM_NORMAL[side][1]), 0.0)  # the object's centre at contact
        ctx.active_hand = side
        ctx.command_hand(side, 0.0)
        at = np.array([start[0], start[1], surface_z + PUSH_HEIGHT_M])
        T_contact = palm_facing(side, d, at)
        T_behind = T_contact.copy()
        T_behind[:3, 3] -= BEHIND_M * d
        T_above = T_behind.copy()
        T_above[2, 3] += ABOVE_M
        self._clear_idle_hand(side, start, target, surface_z)
        self.progress(f"behind {obj}")
        ctx.move(side, [T_above, T_behind], point, "to behind the object", task=self.task)

        reached: dict[str, float] = {}

        def moved_enough(w: WorldState) -> str | None:
            moved = float((np.asarray(w.objects[obj].position) - start) @ d)
            if moved >= s.distance - STOP_LEAD_M:
                reached["moved"] = moved
                return "pushed far enough"
            return None

        T_end = T_contact.copy()
        T_end[:3, 3] += (s.distance + OVERTRAVEL_M) * d
        self.progress(f"pushing {obj} {s.distance * 100:.0f} cm")
        # the palm's spread axis stays up; its yaw is left to the IK (it stays near the exact
        # yaw it reached behind the object, and gives a little where the wrist nears its limit)
        Q = ctx.plan(side, line_poses(ctx.tool_pose(side, point), T_end, PUSH_STEP_M)[1:], point, what="push",
                     orientation="upright", tolerance=0.004)
        try:
            ctx.execute(Q, "push", guard=moved_enough, speed=PUSH_SPEED, settle=0.0)
        except TaskFailure:
            if "moved" not in reached:  # the guard's stop is the goal; anything else is a failure
                raise
        if "moved" not in reached:
            moved = float((np.asarray(ctx.world().objects[obj].position) - start) @ d)
            raise TaskFailure(f"push: the hand went {s.distance + OVERTRAVEL_M:.2f} m but {obj} moved {moved * 100:.1f} cm "
                              f"of {s.distance * 100:.1f} cm (no contact?)")
        ctx.robot.wait(0.2)  # the brake ends; the object comes to rest
        stopped = np.asarray(ctx.world().objects[obj].position, float)
        self.progress("backing off")
        T_here = ctx.tool_pose(side, point)
        T_off = T_here.copy()
        T_off[:3, 3] -= BACK_OFF_M * d
        T_up = T_off.copy()
        T_up[2, 3] += RISE_M
        ctx.move(side, [T_off, T_up], point, "back off", speed=0.7, tolerance=0.01)
        ctx.robot.wait(0.3)
        after = np.asarray(ctx.world().objects[obj].position, float)
        self.outcome = PushOutcome(_vec(start), _vec(target), _vec(stopped), _vec(after),
                                   float((stopped - start) @ d), float(np.linalg.norm((after - stopped)[:2])))
        ctx.notes["push"] = {"object": obj, "start": list(_vec(start)), "target": list(_vec(target)), "end": list(_vec(after)),
                             "moved_m": round(float((after - start) @ d), 4),
                             "error_m": round(float(np.linalg.norm((after - target)[:2])), 4),
                             "retreat_displacement_m": round(self.outcome.retreat_displacement_m, 4)}


    def _clear_idle_hand(self, side: str, start: np.ndarray, target: np.ndarray, surface_z: float) -> None:
        """A push sweeps the surface beside the object: lift the other hand if it hangs over
        the object's path (the robot's own idle hand is an obstacle like any other)."""
        ctx = self.context
        other = "left" if side == "right" else "right"
        T = ctx.world().palms.get(other)
        if T is None or ctx.held_object(other) is not None:
            return
        p = np.asarray(T[:3, 3], float)
        a, b = start[:2], target[:2]
        u = float(np.clip((p[:2] - a) @ (b - a) / max(float((b - a) @ (b - a)), 1e-9), 0.0, 1.0))
        near = float(np.linalg.norm(p[:2] - (a + u * (b - a)))) < IDLE_CLEARANCE_M
        if not near or p[2] - surface_z > IDLE_HEIGHT_M:
            return
        self.progress(f"{other} hand out of the way")
        T_up = ctx.tool_pose(other, (0.0, 0.0, 0.0))
        T_up[2, 3] += IDLE_LIFT_M
        ctx.move(other, [T_up], (0.0, 0.0, 0.0), f"{other} hand out of the way", speed=0.7, tolerance=0.01)
        ctx.notes.setdefault("push_cleared", []).append(other)


def behaviour(task: Task, context: DecoderContext) -> PushBehaviour:
    return PushBehaviour(task, context, name="push")


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """The object rests within :data:`TARGET_TOLERANCE_M` of its target (start + distance ·
    direction, in the surface's plane), upright, and no hand touches it."""
    s = task.skill
    if not isinstance(outcome, PushOutcome):
        return Check(False, "the push did not run")
    body = context.body_of(s.object)
    if any(body in h.bodies for h in world.hands.values()):
        return Check(False, f"a hand still touches {s.object}")
    pose = world.objects[s.object]
    p = np.asarray(pose.position, float)
    err = float(np.linalg.norm((p - np.asarray(outcome.target))[:2]))
    moved = float(np.linalg.norm((p - np.asarray(outcome.start))[:2]))
    tilt = math.degrees(pose.tilt)
    if err > TARGET_TOLERANCE_M:
        return Check(False, f"{s.object} moved {moved * 100:.1f} cm, {err * 100:.1f} cm from its target "
                            f"(tolerance {TARGET_TOLERANCE_M * 100:.0f} cm)")
    if tilt > UPRIGHT_DEG:
        return Check(False, f"{s.object} tilted {tilt:.0f}°")
    if float(np.linalg.norm(pose.linear_velocity)) > AT_REST:
        return Check(False, f"{s.object} still moving")
    return Check(True, f"{s.object} moved {moved * 100:.1f} cm, {err * 100:.1f} cm from its target, tilt {tilt:.0f}°")
