"""Scripted kitchen operations built from the physical primitives only (no task model).

Why: they are the ground truth for "the robot can physically do this in this scene" —
tests and benchmarks run them over randomized seeds, and the decoder's task leaves are
expected to do at least as well.  Each script computes its targets on site from the
measured world (the cup's pose now, the handle area, the hinge) and judges the outcome
from the measured world too.

* :func:`pick_and_place_cup` – grasp the cup on the table with the left hand, lift 15 cm,
  carry 30 cm to the left, place it on the shelf, release, retreat.
* :func:`open_fridge_door` – grasp the fridge handle with the right hand and pull it along
  an arc about the hinge.
* :func:`open_drawer` – grasp the drawer handle with the right hand and pull it straight out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.backend import Backend, WorldState
from lfo_bt.motion.ik import GRASP_POINT_BAR, GRASP_POINT_CUP
from lfo_bt.motion.kinematics import pose_matrix
from lfo_bt.motion.primitives import PrimitiveResult, Primitives, rotation_about

__all__ = ["ScriptReport", "pick_and_place_cup", "open_fridge_door", "open_drawer", "CUP_HAND_YAW"]

#: Yaw of the left palm about the vertical for the cup grasp [rad]: fingers point forward
#: and 29° to the right, so the wrist and elbow stay out to the left of the torso (with the
#: palm square to the table the IK pulled the elbow into the torso on the way in).
CUP_HAND_YAW = -0.5
CUP_GRASP_LIFT = 0.008  # grasp this far above the cup's centre [m] (fingers clear the table)


@dataclass
class ScriptReport:
    """What happened: each primitive's result, the final world, and the figures that matter."""

    ok: bool
    steps: list[PrimitiveResult] = field(default_factory=list)
    world: WorldState | None = None
    figures: dict[str, float] = field(default_factory=dict)
    reason: str = ""

    def summary(self) -> str:
        figs = ", ".join(f"{k}={v:.3g}" for k, v in self.figures.items())
        return f"{'ok' if self.ok else 'FAILED'}: {self.reason} [{figs}]; " + " | ".join(s.reason for s in self.steps)


def _run(report: ScriptReport, result: PrimitiveResult) -> bool:
    report.steps.append(result)
    report.world = result.world
    if not result.ok:
        report.reason = result.reason
    return result.ok


def pick_and_place_cup(backend: Backend, prims: Primitives | None = None, lift: float = 0.15, carry: float = 0.30) -> ScriptReport:
    """Pick the cup from the table, lift ``lift`` [m], carry ``carry`` [m] along +y, place it
    on the shelf and let go.  Success: the cup rests inside ``shelf-top``, tilted < 15°,
    and no hand touches it."""
    P = prims or Primitives(backend)
    env = backend.environment
    side, tool = "left", GRASP_POINT_CUP["left"]
    rep = ScriptReport(False)
    w = backend.world()
    cup0 = w.objects["cup"].position.copy()
    T_grasp = pose_matrix(cup0 + [0.0, 0.0, CUP_GRASP_LIFT])
    T_grasp[:3, :3] = rotation_about((0, 0, 1), CUP_HAND_YAW)
    fingers = T_grasp[:3, 0]

    def holding(w: WorldState) -> str | None:
        p_tool = P.tool_pose(side, tool, w)[:3, 3] - [0.0, 0.0, CUP_GRASP_LIFT]
        d = float(np.linalg.norm(w.objects["cup"].position - p_tool))
        return None if d < 0.04 else f"cup {d * 100:.1f} cm from the grasp point"

    ok = _run(rep, P.approach(side, T_grasp, fingers, 0.07, tool))
    ok = ok and _run(rep, P.grasp(side, "cup"))
    ok = ok and _run(rep, P.move_offset(side, (0.0, 0.0, lift), tool, holding, what="lift"))
    if ok:
        rep.figures["lifted"] = float(rep.world.objects["cup"].position[2] - cup0[2])
    ok = ok and _run(rep, P.move_offset(side, (0.0, carry, 0.0), tool, holding, what="carry"))
    if ok:
        shelf = env.area("shelf-top")
        surface = shelf.center[2] - shelf.size[2] / 2
        cup = rep.world.objects["cup"]
        bottom = cup.position[2] - cup.rotation[2, 2] * 0.045
        ok = _run(rep, P.move_offset(side, (0.0, 0.0, surface + 0.004 - bottom), tool, holding, what="place"))
    ok = ok and _run(rep, P.release(side, "cup"))
    if ok:
        _run(rep, P.retreat(side, -fingers, 0.08, tool))
    w = backend.wait(0.3)
    rep.world = w
    cup = w.objects["cup"]
    rep.figures.update(
        tilt_deg=math.degrees(cup.tilt),
        carried=float(cup.position[1] - cup0[1]),
        hand_force=w.hands[side].force_by_body.get("cup", 0.0),
    )
    inside = env.area("shelf-top").contains(cup.position)
    released = "cup" not in w.hands[side].bodies and "cup" not in w.hands["right"].bodies
    rep.ok = bool(ok and inside and cup.tilt < math.radians(15) and released)
    if ok and not rep.ok:
        rep.reason = f"cup at {np.round(cup.position, 3).tolist()} (in shelf-top: {inside}), tilt {math.degrees(cup.tilt):.1f}°, released: {released}"
    elif rep.ok:
        rep.reason = "cup on the shelf, upright, released"
    return rep


def open_fridge_door(
    backend: Backend,
    prims: Primitives | None = None,
    angle_deg: float = 68.0,
    hand_yaw: float = -0.3,
    turn: float = 0.6,
    grasp_height: float = 0.09,
    tool: tuple[float, float, float] = GRASP_POINT_BAR["right"],
) -> ScriptReport:
    """Grasp the fridge handle (right hand) and pull it along an arc about the hinge by
    ``angle_deg``; the hand turns ``turn`` × the door angle about the bar (wrist limits)."""
    return _open_articulation(backend, prims, "fridge-door", "fridge_door", math.radians(angle_deg), hand_yaw, turn, grasp_height, tool)


def open_drawer(
    backend: Backend,
    prims: Primitives | None = None,
    fraction: float = 0.9,
    hand_yaw: float = -0.3,
    grasp_height: float = 0.06,
    tool: tuple[float, float, float] = GRASP_POINT_BAR["right"],
) -> ScriptReport:
    """Grasp the drawer handle (right hand) and pull ``fraction`` of the drawer's travel."""
    return _open_articulation(backend, prims, "drawer", "drawer", fraction, hand_yaw, 1.0, grasp_height, tool)


def _open_articulation(
    backend: Backend,
    prims: Primitives | None,
    name: str,
    body: str,
    amount: float,
    hand_yaw: float,
    turn: float,
    grasp_height: float,
    tool: tuple[float, float, float],
) -> ScriptReport:
    P = prims or Primitives(backend)
    env = backend.environment
    art = env.articulation(name)
    handle = env.area(art.handle_area)
    side = "right"
    rep = ScriptReport(False)
    p_grasp = np.array(handle.center, float)
    p_grasp[2] = handle.center[2] - handle.size[2] / 2 + grasp_height
    T_grasp = np.eye(4)
    T_grasp[:3, :3] = rotation_about((0, 0, 1), hand_yaw)
    T_grasp[:3, 3] = p_grasp
    fingers = T_grasp[:3, 0]
    axis = np.asarray(art.axis, float)
    anchor = np.asarray(art.anchor, float)
    start = backend.world().articulations[name].value

    def handle_now(w: WorldState) -> np.ndarray:
        v = w.articulations[name].value - start
        if art.kind == "revolute":
            return anchor + rotation_about(axis, v) @ (p_grasp - anchor)
        return p_grasp + axis * v

    offset0: list[np.ndarray] = []

    def follows(w: WorldState) -> str | None:
        d = P.tool_pose(side, tool, w)[:3, 3] - handle_now(w)
        if not offset0:
            offset0.append(d)
        slip = float(np.linalg.norm((d - offset0[0])[:2]))
        return None if slip < 0.04 else f"hand slipped {slip * 100:.1f} cm off the handle"

    # the joint-space move to the pre-pose is not a line: start 16 cm back so it cannot
    # sweep the fingers through the bar, then come in straight
    ok = _run(rep, P.approach(side, T_grasp, fingers, 0.16, tool, free_space=True))
    ok = ok and _run(rep, P.grasp(side, body))
    if ok:
        if art.kind == "revolute":
            ok = _run(rep, P.move_arc(side, anchor, axis, amount, tool, follows, what=f"open {name}", turn=turn))
        else:
            travel = amount * (art.range[1] - art.range[0])
            ok = _run(rep, P.move_offset(side, axis * travel, tool, follows, what=f"open {name}"))
    w = backend.world()
    rep.figures["held_value"] = w.articulations[name].value
    if rep.steps:
        rep.steps.append(P.release(side, body))
        # leave the bar sideways first (palm away from it: the thumb passes behind the bar,
        # the fingers move off it), then back along the fingers
        R = backend.world().palms[side][:3, :3]
        normal = R[:, 1] if side == "right" else -R[:, 1]
        r = P.retreat(side, -normal, 0.04)
        if r.ok:
            r = P.retreat(side, -R[:, 0], 0.05)
        rep.steps.append(r)
    w = backend.wait(0.3)
    rep.world = w
    st = w.articulations[name]
    rep.figures.update(value=st.value, fraction=st.fraction_open)
    if art.kind == "revolute":
        rep.figures["angle_deg"] = math.degrees(st.value)
    rep.ok = ok
    if ok:
        rep.reason = f"{name} opened to {math.degrees(st.value):.1f}°" if art.kind == "revolute" else f"{name} opened {st.fraction_open * 100:.0f} %"
    return rep
