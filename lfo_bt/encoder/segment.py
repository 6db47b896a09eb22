"""What a task daemon sees: a segment of the demonstration and the encoding context.

The skill-parameter finder hands each task plugin's daemon (``task_library/<task>/daemon.py``)
one :class:`Segment` — the manipulating hand's trajectory over the frames of that task —
and the :class:`EncoderContext` shared by the whole operation (environment model, target
object, grasp and release events, the full manipulation path).  Daemons read, never write.

Units: seconds, metres, m/s, m/s²; world frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfo_bt.model.demonstration import Demonstration
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["HandTrajectory", "Target", "Segment", "EncoderContext"]

#: Savitzky–Golay window for positions and their derivatives [frames at ~30 Hz].
SMOOTH_WINDOW = 11


@dataclass(frozen=True)
class HandTrajectory:
    """One hand's palm centre over the whole demonstration, smoothed, with its derivatives."""

    hand: str  #: "right" | "left" (the demonstrator's own)
    t: np.ndarray  #: (T,) [s]
    p: np.ndarray  #: (T, 3) smoothed position [m]
    v: np.ndarray  #: (T, 3) velocity [m/s]
    a: np.ndarray  #: (T, 3) acceleration [m/s²]
    jitter: float = 0.0  #: robust per-axis spread of the raw track about the smoothed one [m]

    @property
    def speed(self) -> np.ndarray:
        return np.linalg.norm(self.v, axis=1)

    @classmethod
    def from_demo(cls, demo: Demonstration, hand: str) -> HandTrajectory:
        """Savitzky–Golay smoothing (quadratic, 11 frames): jitter out, timing of pauses kept."""
        raw = demo.positions(f"HAND_{hand.upper()}")
        t = demo.times()
        dt = float(np.median(np.diff(t))) if len(t) > 1 else 1 / 30
        w = min(SMOOTH_WINDOW, len(t) if len(t) % 2 else len(t) - 1)
        if w < 5:
            z = np.zeros_like(raw)
            return cls(hand, t, raw.copy(), z, z.copy())
        from scipy.signal import savgol_filter  # 2.8 s to import: only when a recording is encoded

        p = savgol_filter(raw, w, 2, axis=0)
        v = savgol_filter(raw, w, 2, deriv=1, delta=dt, axis=0)
        a = savgol_filter(raw, w, 2, deriv=2, delta=dt, axis=0)
        jitter = 1.4826 * float(np.median(np.abs(raw - p)))  # per axis, robust (MAD)
        return cls(hand, t, p, v, a, jitter)


@dataclass(frozen=True)
class Target:
    """The grasped thing, named in the instruction and found in the environment model."""

    name: str
    kind: str  #: "object" | "articulation"
    attributes: dict[str, str] = field(default_factory=dict)  #: the attributes that were spoken
    positions: np.ndarray | None = None  #: (T, 3) [m] from the object track, if any


@dataclass(frozen=True)
class Segment:
    """The frames [start, stop] (inclusive) of one task, and the hand over them."""

    task_type: str
    index: int  #: position in the operation's task list (grasp = 0)
    role: str  #: "grasp" | "head" (detaching, first) | "body" | "tail" (attaching, last) | "release"
    start: int
    stop: int
    hand: HandTrajectory

    @property
    def t(self) -> np.ndarray:
        return self.hand.t[self.start:self.stop + 1]

    @property
    def p(self) -> np.ndarray:
        return self.hand.p[self.start:self.stop + 1]

    @property
    def v(self) -> np.ndarray:
        return self.hand.v[self.start:self.stop + 1]

    @property
    def a(self) -> np.ndarray:
        return self.hand.a[self.start:self.stop + 1]

    @property
    def t_start(self) -> float:
        return float(self.hand.t[self.start])

    @property
    def t_end(self) -> float:
        return float(self.hand.t[self.stop])


@dataclass(frozen=True)
class EncoderContext:
    """Everything about the operation a daemon may need beyond its own segment."""

    demo: Demonstration
    environment: EnvironmentModel | None
    target: Target
    hand: HandTrajectory
    grasp_frame: int
    release_frame: int
    manipulation: tuple[int, int]  #: first and last frame the hand moves the target [frames]
    sequence: tuple[str, ...]

    @property
    def manipulation_path(self) -> np.ndarray:
        """(N, 3) smoothed hand positions from the grasp to the release [m].

        From pause middle to pause middle, not just the frames the hand is seen moving:
        the held pauses lie on the constraint too (the arc's ends), and the slow first and
        last centimetres a motion threshold cuts off are what a short arc's radius needs.
        """
        return self.hand.p[self.grasp_frame:self.release_frame + 1]
