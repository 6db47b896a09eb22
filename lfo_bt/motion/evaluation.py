"""Posture-mimicry evaluation: does the IK reproduce demonstrated arm postures?

Why: the paper's claim is that the robot mimics the human's arm posture while reaching the
on-site target.  We measure it with demonstrations that are *consistent by construction*:
sample a collision-free robot configuration, take its hand pose as the target and its
digitized segment codes as the "demonstrated" posture, then solve from a different start
(the zero pose) and check that the solution's segments digitize to the same codes while
the hand stays on target.  The unit test asserts the figure; the benchmark reports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo_bt.errors import PlanningError
from lfo_bt.model.posture import Direction
from lfo_bt.motion.ik import HandTarget, IKOptions, PostureTarget, solve_ik
from lfo_bt.motion.kinematics import (
    ARM_JOINTS,
    CONTROLLED_JOINTS,
    PALM_FRAME,
    WAIST_JOINTS,
    RobotKinematics,
    limits_arrays,
)

__all__ = ["Demonstration", "MimicryReport", "sample_demonstrations", "evaluate_mimicry"]


@dataclass(frozen=True)
class Demonstration:
    """A hand target with the posture that produced it."""

    side: str
    T_world_tool: np.ndarray  # tool frame pose (palm axes, origin at the tool point)
    p_palm_tool: tuple[float, float, float]
    upper_arm: Direction
    forearm: Direction
    q_demo: np.ndarray  # the configuration it came from (CONTROLLED_JOINTS) [rad]


@dataclass(frozen=True)
class MimicryReport:
    """Outcome over a set of demonstrations."""

    n: int
    matched: int  # both codes reproduced and hand within ``hand_tolerance``
    reached: int  # hand within ``hand_tolerance``
    failed: int  # PlanningError raised
    hand_tolerance: float  # [m]
    max_position_error: float  # over solved cases [m]
    within_limits: bool  # every solution inside the URDF position limits
    min_collision_distance: float  # over solved cases [m]

    @property
    def agreement(self) -> float:
        """Fraction of demonstrations whose posture was reproduced with the hand on target."""
        return self.matched / self.n if self.n else math.nan


def sample_demonstrations(
    kin: RobotKinematics,
    n: int,
    sides: tuple[str, ...] = ("right", "left"),
    seed: int = 0,
    p_palm_tool: dict[str, tuple[float, float, float]] | None = None,
    range_fraction: float = 0.6,
    min_clearance: float = 0.02,
) -> list[Demonstration]:
    """``n`` demonstrations from random collision-free configurations (alternating sides).

    Arm joints are drawn uniformly in the central ``range_fraction`` of their range, waist
    joints within ±0.2 rad; configurations closer than ``min_clearance`` [m] to a self-
    collision are rejected.  ``kin``'s state is overwritten.
    """
    rng = np.random.default_rng(seed)
    lim = limits_arrays()
    centre, half = (lim["lower"] + lim["upper"]) / 2, (lim["upper"] - lim["lower"]) / 2
    out: list[Demonstration] = []
    while len(out) < n:
        side = sides[len(out) % len(sides)]
        q = np.zeros(len(CONTROLLED_JOINTS))
        for i, name in enumerate(CONTROLLED_JOINTS):
            if name in WAIST_JOINTS:
                q[i] = rng.uniform(-0.2, 0.2)
            elif name in ARM_JOINTS[side]:
                q[i] = rng.uniform(centre[i] - range_fraction * half[i], centre[i] + range_fraction * half[i])
        kin.set_q(q)
        if kin.with_collisions and kin.self_collision_distance() < min_clearance:
            continue
        tool = (p_palm_tool or {}).get(side, (0.0, 0.0, 0.0))
        T = kin.T_world_frame(PALM_FRAME[side])
        T_tool = T.copy()
        T_tool[:3, 3] = T[:3, :3] @ np.asarray(tool) + T[:3, 3]
        up, fore = kin.posture_codes(side)
        out.append(Demonstration(side, T_tool, tool, up, fore, q))
    return out


def evaluate_mimicry(
    kin: RobotKinematics,
    demos: list[Demonstration],
    q_start: np.ndarray | None = None,
    options: IKOptions = IKOptions(raise_on_failure=False),
    hand_tolerance: float = 0.01,
) -> MimicryReport:
    """Solve every demonstration from ``q_start`` (default zero pose) and count agreement."""
    q0 = np.zeros(len(CONTROLLED_JOINTS)) if q_start is None else np.asarray(q_start, float)
    lim = limits_arrays()
    matched = reached = failed = 0
    max_err, min_dist, within = 0.0, math.inf, True
    for d in demos:
        try:
            res = solve_ik(
                kin,
                [HandTarget.from_pose(d.side, d.T_world_tool, d.p_palm_tool)],
                [PostureTarget(d.side, d.upper_arm, d.forearm)],
                q_start=q0,
                options=options,
            )
        except PlanningError:
            failed += 1
            continue
        err = res.hands[d.side].position_error
        max_err = max(max_err, err)
        min_dist = min(min_dist, res.min_collision_distance)
        within &= bool(np.all(res.q_array >= lim["lower"] - 1e-9) and np.all(res.q_array <= lim["upper"] + 1e-9))
        if err <= hand_tolerance:
            reached += 1
            matched += bool(res.posture_match[d.side])
    return MimicryReport(len(demos), matched, reached, failed, hand_tolerance, max_err, within, min_dist)
