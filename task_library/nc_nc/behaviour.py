"""NC-NC (carry): the demonstrated waypoints, re-anchored to where the object really is."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo_bt.skills import Check, DecoderContext, Task, TaskBehaviour, WorldState, grasp_point

#: The tool point must end within this distance of the last (re-anchored) waypoint [m].
END_TOLERANCE_M = 0.03
CARRY_SPEED = 0.8  #: share of the planner's limits while carrying
CARRY_TOLERANCE_M = 0.006  #: [m] IK position tolerance along the carry (free space)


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
        poses = []
        for p in W[1:]:
            T = T0.copy()
            T[:3, 3] = p
            poses.append(T)
        self.outcome = CarryOutcome(tuple(float(x) for x in W[-1]))
        self.progress(f"carry {obj} ({len(poses)} waypoints)")
        ctx.move(side, poses, point, f"carry {obj}", speed=CARRY_SPEED, orientation="upright", tolerance=CARRY_TOLERANCE_M, task=self.task)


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
