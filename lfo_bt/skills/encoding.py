"""What an encoder daemon builds on (paper Sec. IV-C): the demonstration segment, trajectory
fits, the force direction of a contact transition, the area at the hand, and the one scale
fit scores are given on.

A daemon fills its task's skill parameters from a :class:`Segment` (the frames of its task, with
the manipulating hand's smoothed path) and an :class:`EncoderContext` (the whole demonstration,
the grasp and release frames, the environment model, the target object).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lfo_bt.encoder.fitting import CircleFit, LineFit, PlaneFit, arc_resample, fit_circle, fit_line, fit_plane, unit
from lfo_bt.encoder.segment import EncoderContext, Segment
from lfo_bt.errors import BadInput

__all__ = [
    "BadInput",
    "Segment",
    "EncoderContext",
    "PlaneFit",
    "LineFit",
    "CircleFit",
    "fit_plane",
    "fit_line",
    "fit_circle",
    "arc_resample",
    "unit",
    "vec3",
    "force_direction",
    "area_near",
    "residual_score",
    "RESIDUAL_SCALE_M",
    "REST_WINDOW_FRAMES",
]

#: The tracking error σ the fit scale assumes [m]: a hand path 1 cm RMS off a task's model
#: costs ½.
RESIDUAL_SCALE_M = 0.01
REST_WINDOW_FRAMES = 7  #: a resting hand's position is the median of this many frames


def vec3(v: Sequence[float] | np.ndarray) -> tuple[float, float, float]:
    """A 3-vector as the plain tuple skill models store."""
    return (float(v[0]), float(v[1]), float(v[2]))


def residual_score(rms_m: float) -> float:
    """The one scale every daemon's ``fit`` is on, so the detector can arbitrate between tasks
    of different plugins: the mean log-likelihood per point of the hand path under the task's
    geometric model with Gaussian tracking error σ = :data:`RESIDUAL_SCALE_M`, relative to a
    perfect fit, −½ (RMS residual / σ)².  0 is a perfect fit (and the score of a task whose
    model says nothing about the path's shape: a contact transition); a model with more free
    parameters subtracts its prior cost on the same scale (an arc over a line: 0.5)."""
    return -0.5 * (rms_m / RESIDUAL_SCALE_M) ** 2


def _rest_edge(ctx: EncoderContext, frame: int, before: bool) -> np.ndarray:
    """Where the hand rests at the edge of a pause (the last :data:`REST_WINDOW_FRAMES` frames
    before the motion starts, or the first after it ends) [m]: a long pause (a person settling
    the grip for seconds) may drift, and the transition starts from where the hand is when it
    moves, not from the pause's middle."""
    n = REST_WINDOW_FRAMES
    p = ctx.hand.p
    return np.median(p[max(0, frame - n + 1):frame + 1] if before else p[frame:frame + n], axis=0)


def force_direction(seg: Segment, ctx: EncoderContext) -> tuple[float, float, float]:
    """Force direction of a contact transition: the hand's acceleration integrated twice over
    the segment, from rest (head) or to rest (tail) — its displacement from (to) where the
    hand rests at the edge of the grasp (release) pause.

    Integrating once (Δv, the paper's "acceleration of the hand") over the few frames of a
    transition is dominated by tracker jitter on a slow pull; the double integral keeps the
    same direction for a motion that starts or ends at rest, and anchoring it on the pause's
    median position averages the jitter out.
    """
    if seg.role == "head":
        disp = seg.p[-1] - _rest_edge(ctx, ctx.manipulation[0], before=True)
    elif seg.role == "tail":
        disp = _rest_edge(ctx, ctx.manipulation[1], before=False) - seg.p[0]
    else:
        disp = seg.p[-1] - seg.p[0]
    if np.linalg.norm(disp) < 1e-4:
        raise BadInput("encoder", f"{seg.task_type}: the hand does not move in frames {seg.start}..{seg.stop}")
    return vec3(unit(disp))


def area_near(ctx: EncoderContext, points: Sequence[np.ndarray]) -> str:
    """The environment model's area holding the first of ``points`` that lies in one; else the
    area whose box is nearest the first point."""
    env = ctx.environment
    if env is None:
        raise BadInput(ctx.demo.sensor.source, "no environment model: grasp and release locations need one "
                                               "(lfo-bt encode --scene kitchen)")
    for p in points:
        name = env.area_at(p)
        if name is not None:
            return name
    p = points[0]

    def gap(a) -> float:
        d = np.abs(a.local(p)) - np.asarray(a.size) / 2
        return float(np.linalg.norm(np.maximum(d, 0.0)))

    return min(env.areas, key=gap).name
