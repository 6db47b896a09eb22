"""The skill-parameter daemons' shared mechanics (paper Sec. IV-C), one function per kind.

Each task plugin's ``daemon.py`` (``task_library/<task>/daemon.py``) binds one of these to
its skill model, so the geometry lives here once and a task's daemon reads as a sentence:
"PR-PR: a line fit of the manipulating hand".

* position parameters — NC-NC: waypoints every :data:`WAYPOINT_SPACING_M` of the path;
  PC-PC: plane fit; PR-PR: line fit; RV-RV: circle fit (of the whole manipulation, which
  all lies on the constraint, reported for the task's own frames);
* force parameters — force-goal tasks: the direction of the hand's acceleration
  integrated over the transition (see :func:`_direction`); hybrid tasks: the axes orthogonal to the allowed motion; the
  magnitude is the skill model's default, overridable at execution;
* grasp/release — object, spoken attributes, hand, grasp type (by affordance), and the
  environment model's area at the hand (Table II).
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.encoder.fitting import arc_resample, fit_circle, fit_line, fit_plane, unit
from lfo_bt.encoder.segment import EncoderContext, Segment
from lfo_bt.errors import BadInput
from lfo_bt.model.skills import (
    ArcSkill,
    AttachingAxisSkill,
    DetachingAxisSkill,
    GraspSkill,
    LineSkill,
    PlaneSkill,
    ReleaseSkill,
    WaypointsSkill,
)

__all__ = [
    "WAYPOINT_SPACING_M",
    "PLANE_SPACING_M",
    "attaching_axis",
    "detaching_axis",
    "waypoints",
    "plane",
    "line",
    "arc",
    "grasp",
    "release",
    "fit_neutral",
    "fit_line_score",
    "fit_arc_score",
    "fit_plane_score",
]

WAYPOINT_SPACING_M = 0.05
PLANE_SPACING_M = 0.02
#: Scale of trajectory residuals in fit scores [m]: a residual this large costs 1.
_RESIDUAL_SCALE = 0.01
#: What an arc's extra parameters (centre, radius) must buy back over a line, in score units.
_ARC_COMPLEXITY = 1.0


def _v3(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _unit3(v: np.ndarray) -> tuple[float, float, float]:
    return _v3(unit(v))


# --- force goal ----------------------------------------------------------------------------


def _rest(ctx: EncoderContext, frame: int) -> np.ndarray:
    """Where the hand rests in the pause around ``frame``: the median of 7 frames [m]."""
    p = ctx.hand.p
    return np.median(p[max(0, frame - 3):frame + 4], axis=0)


def _rest_edge(ctx: EncoderContext, frame: int, before: bool) -> np.ndarray:
    """Where the hand rests at the edge of a pause (the last 7 frames before the motion starts,
    or the first 7 after it ends) [m]: a long pause — a person settling the grip for seconds —
    may drift, and the transition starts from where the hand is when it moves, not from the
    pause's middle."""
    p = ctx.hand.p
    return np.median(p[max(0, frame - 6):frame + 1] if before else p[frame:frame + 7], axis=0)


def _direction(seg: Segment, ctx: EncoderContext) -> tuple[float, float, float]:
    """Force direction of a contact transition: the hand's acceleration integrated twice over
    the segment, from rest (head) or to rest (tail) — i.e. its displacement from (to) the
    resting point of the grasp (release) pause.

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
    return _unit3(disp)


def attaching_axis(seg: Segment, ctx: EncoderContext) -> AttachingAxisSkill:
    """Table I "attaching axis" row (PC-NC, PR-OP, RV-OR): force direction from the hand's Δv."""
    return AttachingAxisSkill(axis=_direction(seg, ctx))


def detaching_axis(seg: Segment, ctx: EncoderContext) -> DetachingAxisSkill:
    """Table I "detaching axis" row (NC-PC, OP-PR, OR-RV): force direction from the hand's Δv."""
    return DetachingAxisSkill(axis=_direction(seg, ctx))


# --- position goal / hybrid ------------------------------------------------------------------


def waypoints(seg: Segment, ctx: EncoderContext) -> WaypointsSkill:
    """NC-NC: the hand path, spatially discretized."""
    wp = arc_resample(seg.p, WAYPOINT_SPACING_M)
    return WaypointsSkill(waypoints=[_v3(w) for w in wp])


def plane(seg: Segment, ctx: EncoderContext) -> PlaneSkill:
    """PC-PC: plane fit; the force presses into it (−normal, the normal facing the hand's side, up)."""
    pl = fit_plane(seg.p)
    n = pl.normal if pl.normal[2] >= 0 else -pl.normal
    u = pl.axes[0]
    v = np.cross(n, u)
    origin = seg.p[0] - float((seg.p[0] - pl.centroid) @ n) * n
    path = arc_resample(seg.p, PLANE_SPACING_M)
    rel = path - origin
    traj = [(float(r @ u), float(r @ v)) for r in rel]
    return PlaneSkill(origin=_v3(origin), plane_axes=(_v3(u), _v3(v)), trajectory=traj, axis=_unit3(-n))


def line(seg: Segment, ctx: EncoderContext) -> LineSkill:
    """PR-PR: line fit of the manipulation; distance travelled along it in this task's frames."""
    fit = fit_line(ctx.manipulation_path)
    d = fit.direction
    dist = max(0.0, float((seg.p[-1] - seg.p[0]) @ d))
    return LineSkill(origin=_v3(seg.p[0]), axis=_v3(d), distance=dist)


def arc(seg: Segment, ctx: EncoderContext) -> ArcSkill:
    """RV-RV: circle fit of the manipulation → hinge axis, centre, radius; angle of this task."""
    c = fit_circle(ctx.manipulation_path)
    n = c.normal
    p0, p1 = seg.p[0], seg.p[-1]
    center = c.center + float((p0 - c.center) @ n) * n  # on the hinge, level with the hand
    a, b = p0 - center, p1 - center
    a -= (a @ n) * n
    b -= (b @ n) * n
    angle = math.atan2(float(np.cross(a, b) @ n), float(a @ b))
    return ArcSkill(center=_v3(center), hinge_axis=_v3(n), radius=float(c.radius), angle=angle,
                    axis=_unit3(center - p0 - ((center - p0) @ n) * n))


# --- fit scores (higher is better) --------------------------------------------------------------


def fit_neutral(seg: Segment, ctx: EncoderContext) -> float:
    """A contact transition says nothing about the shape of the path: neutral."""
    return 0.0


def fit_line_score(seg: Segment, ctx: EncoderContext) -> float:
    """−(RMS distance from the best line / 1 cm)²."""
    p = ctx.manipulation_path
    if len(p) < 3:
        return -1e3
    return -((fit_line(p).rms / _RESIDUAL_SCALE) ** 2)


def fit_arc_score(seg: Segment, ctx: EncoderContext) -> float:
    """−(RMS from the best circle / 1 cm)² − a complexity cost; an implausible hinge (radius
    outside 8 cm – 1.5 m, or a sweep under 15°) scores −1000."""
    p = ctx.manipulation_path
    if len(p) < 5:
        return -1e3
    c = fit_circle(p)
    if not (0.08 <= c.radius <= 1.5) or c.angle < math.radians(15):
        return -1e3
    return -((c.rms / _RESIDUAL_SCALE) ** 2) - _ARC_COMPLEXITY


def fit_plane_score(seg: Segment, ctx: EncoderContext) -> float:
    """−(RMS out-of-plane / 1 cm)²."""
    return -((fit_plane(seg.p).rms / _RESIDUAL_SCALE) ** 2)


# --- grasp and release ----------------------------------------------------------------------------


def _area_near(ctx: EncoderContext, points: list[np.ndarray]) -> str:
    env = ctx.environment
    if env is None:
        raise BadInput(ctx.demo.sensor.source, "no environment model: grasp and release locations need one "
                                               "(lfo-bt encode --scene kitchen)")
    for p in points:
        name = env.area_at(p)
        if name is not None:
            return name
    # nearest box surface to the first point
    p = points[0]

    def gap(a) -> float:
        d = np.abs(p - np.asarray(a.center)) - np.asarray(a.size) / 2
        return float(np.linalg.norm(np.maximum(d, 0.0)))

    return min(env.areas, key=gap).name


def grasp(seg: Segment, ctx: EncoderContext) -> GraspSkill:
    """Table II grasp: object, spoken attributes, hand, grasp type, grasp location."""
    tgt = ctx.target
    g = ctx.grasp_frame
    hand_at = ctx.hand.p[g]
    if tgt.kind == "articulation" and ctx.environment is not None:
        art = ctx.environment.articulation(tgt.name)
        location = art.handle_area
        grasp_type = "power" if art.kind == "revolute" else "hook"
    else:
        # where the object is (its track), else where the hand is: a hand taking a can from above
        # is over the next area up
        pts = ([tgt.positions[g]] if tgt.positions is not None else []) + [hand_at]
        location = _area_near(ctx, pts)
        # affordance: a cylinder taken from above is a precision grasp, anything else power
        a = max(0, g - 15)
        approach = ctx.hand.p[g] - ctx.hand.p[a]
        from_above = np.linalg.norm(approach) > 1e-3 and float(unit(approach)[2]) < -0.8
        shape = ""
        if ctx.environment is not None:
            obj = next((o for o in ctx.environment.objects if o.name == tgt.name), None)
            shape = (obj.attributes.get("shape", "") if obj else "")
        grasp_type = "precision" if from_above and shape == "cylinder" else "power"
    return GraspSkill(object=tgt.name, attributes=dict(tgt.attributes), grasp_type=grasp_type,
                      hand=ctx.hand.hand, location=location)


def release(seg: Segment, ctx: EncoderContext) -> ReleaseSkill:
    """Table II release: the area where the hand lets go."""
    tgt = ctx.target
    r = ctx.release_frame
    if tgt.kind == "articulation" and ctx.environment is not None:
        return ReleaseSkill(location=ctx.environment.articulation(tgt.name).handle_area)
    pts = [ctx.hand.p[r]] + ([tgt.positions[r]] if tgt.positions is not None else [])
    return ReleaseSkill(location=_area_near(ctx, pts))
