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

The same samples feed the tree display (:meth:`PostureWatch.annotation`): while a task runs,
its node shows the demonstrated and the robot's current code side by side (no extra IK: the
last sample's forward kinematics, read again every 0.1 s of robot time by the monitor); when
it has ended, its whole-task agreement.  A running task's end is not known yet, so the live
line maps robot time 1:1 onto the demonstration from the segment's start, held at its end;
the report's scores (and the line printed when the task ends) use the proportional mapping
of the task's whole run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfo_bt.model.posture import PostureSequence, digitize, direction_vector
from lfo_bt.motion.kinematics import BODY_FRAME, CONTROLLED_JOINTS, SEGMENT_POINT_FRAMES

__all__ = ["PostureWatch", "SAMPLE_EVERY", "short_code", "side_by_side", "agreement_line", "ended_line"]

SAMPLE_EVERY = 4  #: control cycles between samples (125 Hz / 4 ≈ the 30 Hz of a recording)
SEGMENTS = ("upper_arm", "forearm")
_LABEL = {"upper_arm": "upper", "forearm": "fore"}  #: how the tree names a segment


@dataclass
class _TaskSamples:
    label: str
    side: str
    posture: PostureSequence | None
    t_start: float | None  #: demonstrated segment [s, demonstration time]
    t_end: float | None
    times: list[float] = field(default_factory=list)  #: robot time of each sample [s]
    vectors: dict[str, list[np.ndarray]] = field(default_factory=lambda: {s: [] for s in SEGMENTS})
    index: tuple[int, int] | None = None  #: (operation, task) in the executed document
    key: str = ""  #: the report's key: the label, ``label #2`` … when another task had it
    scores: dict[str, dict[str, Any] | None] | None = None  #: per segment, once the task ended
    task: Any = None  #: the model's task


def short_code(code: Any) -> str:
    """A code as the tree prints it: ``right-forward-high`` → ``right-fwd-high``."""
    name = getattr(code, "value", code)
    return str(name).replace("forward", "fwd").replace("backward", "back")


def side_by_side(pairs: dict[str, tuple[Any, Any]]) -> str:
    """``posture upper fwd-low / fwd-low ✓, fore fwd-middle / place-low ✗``: per segment the
    demonstrated code, then the robot's."""
    parts = []
    for seg, (demo, robot) in pairs.items():
        mark = "✓" if getattr(demo, "value", demo) == getattr(robot, "value", robot) else "✗"
        parts.append(f"{_LABEL[seg]} {short_code(demo)} / {short_code(robot)} {mark}")
    return "posture " + ", ".join(parts)


def agreement_line(scores: dict[str, dict[str, Any] | None], short: bool = True) -> str | None:
    """``posture upper 83 % agree, median 12°, end fwd-low / fwd-low ✓; fore …``, from a task's
    scores (the report's per-segment entries; at the end the demonstrated code, then the
    robot's; ``short``: codes as :func:`short_code` writes them); None when no segment was scored."""
    name = short_code if short else str
    parts = []
    for seg in SEGMENTS:
        sc = scores.get(seg)
        if not sc:
            continue
        text = f"{_LABEL[seg]} {100 * sc['agreement']:.0f} % agree, median {sc['median_angle_deg']:.0f}°"
        if sc.get("demonstrated_end") is not None and sc.get("executed_end") is not None:
            demo, robot = sc["demonstrated_end"], sc["executed_end"]
            text += f", end {name(demo)} / {name(robot)} {'✓' if demo == robot else '✗'}"
        parts.append(text)
    return "posture " + "; ".join(parts) if parts else None


def ended_line(scores: dict[str, dict[str, Any] | None]) -> str | None:
    """An ended task's node in the tree: ``posture upper 83 % agree (median 12°, end ✓), fore
    40 % (31°, end ✗)`` — the codes themselves are in ``lfo-bt show MODEL --report R``."""
    parts = []
    for seg in SEGMENTS:
        sc = scores.get(seg)
        if sc:
            end = "✓" if sc.get("end_match") else "✗"
            parts.append(f"{_LABEL[seg]} {100 * sc['agreement']:.0f} %"
                         f"{' agree' if not parts else ''} ({'median ' if not parts else ''}{sc['median_angle_deg']:.0f}°, end {end})")
    return "posture " + ", ".join(parts) if parts else None


class PostureWatch:
    """Samples the manipulating arm's segment directions while tasks run; :meth:`report` scores them."""

    def __init__(self, kinematics: Any):
        self.kin = kinematics
        self.tasks: list[_TaskSamples] = []
        self._current: _TaskSamples | None = None
        self._cycle = 0
        self._index: dict[int, tuple[int, int]] = {}
        self._by_task: dict[int, _TaskSamples] = {}  #: id(task) → its latest samples

    def index_tasks(self, doc: Any) -> None:
        """Remember each task's (operation, task) place in the executed document, so the
        report names it (``lfo-bt show --report`` matches a report to a model by it)."""
        self._index = {id(t): (i, j) for i, op in enumerate(doc.operations) for j, t in enumerate(op.tasks)}

    # --- the decoder context calls these ----------------------------------------------------
    def begin(self, label: str, task: Any, side: str) -> None:
        """A task's behaviour started."""
        cur = _TaskSamples(label, side, getattr(task, "posture", None), getattr(task, "t_start", None),
                           getattr(task, "t_end", None), index=self._index.get(id(task)), task=task)
        prev = self._by_task.get(id(task))
        if prev is not None:  # the same task started again: its new run replaces the old
            self.tasks.remove(prev)
            cur.key = prev.key
        else:  # two operations each have a "grasp": the second is "grasp #2" (as in the tree monitor)
            keys = {ts.key for ts in self.tasks}
            cur.key, n = label, 2
            while cur.key in keys:
                cur.key, n = f"{label} #{n}", n + 1
        self._current = cur
        self.tasks.append(cur)
        self._by_task[id(task)] = cur

    def end(self) -> None:
        cur = self._current
        if cur is not None:
            cur.scores = {seg: self._score(cur, seg) for seg in SEGMENTS}
        self._current = None

    # --- the tree display reads these -------------------------------------------------------
    @property
    def current_task(self) -> Any:
        """The model task whose behaviour is running now (None between tasks)."""
        return self._current.task if self._current is not None else None

    def annotation(self, node: Any) -> str | None:
        """What a task's node shows: while it runs, the demonstrated and the robot's current
        code of each segment (:func:`side_by_side`); once ended, its agreement
        (:func:`ended_line`); None for other nodes, or a task without a demonstrated
        posture.  Reads only stored samples."""
        ts = self._by_task.get(id(getattr(node, "task", None)))
        if ts is None:
            return None
        if ts is not self._current:
            return ended_line(ts.scores) if ts.scores else None
        post = ts.posture
        if post is None or not post.frames or not ts.times:
            return None
        d0 = ts.t_start if ts.t_start is not None else post.frames[0].t
        d1 = ts.t_end if ts.t_end is not None else post.frames[-1].t
        frame = post.at(min(d1, d0 + ts.times[-1] - ts.times[0]))
        pairs = {}
        for seg in SEGMENTS:
            v = ts.vectors[seg][-1]
            if float(np.linalg.norm(v)) < 1e-9:
                return None
            pairs[seg] = (frame.code(f"{ts.side}_{seg}"), digitize(v))
        return side_by_side(pairs)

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
            out[ts.key or ts.label] = {
                **({"operation": ts.index[0], "task": ts.index[1]} if ts.index is not None else {}),
                "side": ts.side,
                "samples": len(ts.times),
                "posture_targeted": bool((targeted or {}).get(ts.label, False)),
                "infeasible": list((infeasible or {}).get(ts.label, [])),
                **(ts.scores if ts.scores is not None else {seg: self._score(ts, seg) for seg in SEGMENTS}),
            }
        return out
