"""How closely the robot took the person's posture: measured in every run.

Every few control cycles the robot's upper-arm and forearm directions of the manipulating arm
are read in the torso frame (forward kinematics of the *measured* joints: shoulder → elbow →
wrist points, :data:`SEGMENT_POINT_FRAMES`, in :data:`BODY_FRAME`) and digitized to the 26
codes.  When a task ends, its cycles are mapped proportionally onto the demonstrated
segment (robot time ``t0..t1`` → demonstration time ``t_start..t_end``) and compared with the
demonstrated code at that instant: the code agrees or not, and the angle between the robot's
direction and the demonstrated code's direction is taken.

The demonstrator's arms map onto the robot's by the hand that manipulated: the task model's
grasp hand is the robot's manipulating hand, and ``right_*``/``left_*`` codes map onto the
robot's right/left arm.  The 26 directions are defined in a body frame (forward, left, up)
that is the torso frame of both bodies, so "forearm forward-high" means the same to both.

This measures; it does not steer.  Whether the IK *followed* the posture is reported per
task as ``posture_targeted`` (the planner was given the demonstrated posture).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfo_bt.model.posture import PostureSequence, digitize, direction_vector
from lfo_bt.motion.kinematics import BODY_FRAME, CONTROLLED_JOINTS, SEGMENT_POINT_FRAMES

__all__ = ["PostureWatch", "SAMPLE_EVERY"]

SAMPLE_EVERY = 4  #: control cycles between samples (125 Hz / 4 ≈ the 30 Hz of a recording)
SEGMENTS = ("upper_arm", "forearm")


@dataclass
class _TaskSamples:
    label: str
    side: str
    posture: PostureSequence | None
    t_start: float | None  #: demonstrated segment [s, demonstration time]
    t_end: float | None
    times: list[float] = field(default_factory=list)  #: robot time of each sample [s]
    vectors: dict[str, list[np.ndarray]] = field(default_factory=lambda: {s: [] for s in SEGMENTS})


class PostureWatch:
    """Samples the manipulating arm's segment directions while tasks run; :meth:`report` scores them."""

    def __init__(self, kinematics: Any):
        self.kin = kinematics
        self.tasks: list[_TaskSamples] = []
        self._current: _TaskSamples | None = None
        self._cycle = 0

    # --- the decoder context calls these ----------------------------------------------------
    def begin(self, label: str, task: Any, side: str) -> None:
        """A task's behaviour started."""
        self._current = _TaskSamples(label, side, getattr(task, "posture", None), getattr(task, "t_start", None),
                                     getattr(task, "t_end", None))
        self.tasks.append(self._current)

    def end(self) -> None:
        self._current = None

    def sample(self, world: Any) -> None:
        """One control cycle: every :data:`SAMPLE_EVERY`-th, read the arm's directions."""
        self._cycle += 1
        cur = self._current
        if cur is None or self._cycle % SAMPLE_EVERY:
            return
        self.kin.set_q({n: world.joint_positions[n] for n in CONTROLLED_JOINTS})
        R = self.kin.T_world_frame(BODY_FRAME)[:3, :3]
        shoulder, elbow, wrist = (self.kin.T_world_frame(f)[:3, 3] for f in SEGMENT_POINT_FRAMES[cur.side])
        cur.times.append(float(world.time))
        cur.vectors["upper_arm"].append(R.T @ (elbow - shoulder))
        cur.vectors["forearm"].append(R.T @ (wrist - elbow))

    # --- scoring ----------------------------------------------------------------------------
    @staticmethod
    def _score(ts: _TaskSamples, segment: str) -> dict[str, Any] | None:
        post = ts.posture
        if post is None or not post.frames or not ts.times:
            return None
        t0, t1 = ts.times[0], ts.times[-1]
        d0 = ts.t_start if ts.t_start is not None else post.frames[0].t
        d1 = ts.t_end if ts.t_end is not None else post.frames[-1].t
        agree, angles = [], []
        for t, v in zip(ts.times, ts.vectors[segment]):
            s = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
            frame = post.at(d0 + s * (d1 - d0))
            demo = frame.code(f"{ts.side}_{segment}")
            n = float(np.linalg.norm(v))
            if n < 1e-9:
                continue
            agree.append(digitize(v) == demo)
            angles.append(math.degrees(math.acos(float(np.clip(v @ direction_vector(demo) / n, -1.0, 1.0)))))
        if not agree:
            return None
        end_demo = post.at(d1).code(f"{ts.side}_{segment}")
        return {
            "agreement": float(np.mean(agree)),
            "end_match": bool(digitize(ts.vectors[segment][-1]) == end_demo),
            "median_angle_deg": float(np.median(angles)),
            "demonstrated_end": end_demo.value,
            "executed_end": digitize(ts.vectors[segment][-1]).value,
        }

    def report(self, targeted: dict[str, bool] | None = None, infeasible: dict[str, list[dict[str, Any]]] | None = None) -> dict[str, Any]:
        """Per task (by its node label): the manipulating arm, samples, and per segment the
        whole-task agreement, the end-of-task match and the median angle [deg]; tasks with no
        demonstrated posture are listed with ``null`` scores.  ``infeasible``: per task, the
        planned paths' waypoints that could not follow the posture and why (the IK solved
        them with the posture weaker or without it: a branch flip, no solution)."""
        out: dict[str, Any] = {}
        for ts in self.tasks:
            out[ts.label] = {
                "side": ts.side,
                "samples": len(ts.times),
                "posture_targeted": bool((targeted or {}).get(ts.label, False)),
                "infeasible": list((infeasible or {}).get(ts.label, [])),
                **{seg: self._score(ts, seg) for seg in SEGMENTS},
            }
        return out
