"""Did the world end where the operation means it to?  Judged from the *reported world state*.

A run's exit status says the tree finished; it does not say the cup stands on the shelf.
The evaluator therefore judges every trial again from the final world state the run
reports (``world`` and ``notes`` of :mod:`lfo_bt.decoder.report`), with one criterion per
kind of operation — the same thresholds ``benchmarks/bench_run.py`` has always used:

* ``placed`` (pick-carry-place): the object's centre inside the release area's box, tilt
  < 15°, and no hand touching it;
* ``door`` on a revolute articulation: for an opening ≥ 60°, or ≥ 90 % of the demonstrated
  sweep when the person opened it less than 67° (RV-RV's postcondition: a robot that opens
  the door as far as it was shown has done the task); ≤ 2° at the end for a closing;
* ``drawer`` on a prismatic articulation: ≥ 80 % of the travel for an opening, within 6 mm of
  closed at the end for a closing;
* ``wipe`` (a PC-PC stroke): the measured normal force within ±50 % of the model's for
  ≥ 80 % of the stroke, and ≥ 80 % of the demonstrated path covered.

Which criterion applies is read from what was taught — the task sequence, the grasped
object and the release area, either from a task model or from a synthetic person's ground
truth — so it is never chosen by a file name.  A criterion is a small JSON-able dict, stored
with every trial, so a result can be re-judged from ``trials.jsonl`` alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from lfo_bt.model.environment import Area

__all__ = ["Verdict", "infer_criterion", "criterion_for_model", "judge", "describe"]

TILT_MAX_DEG = 15.0
DOOR_OPEN_MIN_DEG = 60.0
#: share of a demonstrated door sweep that counts as open when it is below DOOR_OPEN_MIN_DEG
#: (the same rule as task_library/rv_rv's ``required_sweep``; the engine may not import it)
DOOR_REACHED_SHARE = 0.9
DOOR_CLOSED_MAX_DEG = 2.0
DRAWER_OPEN_MIN_FRACTION = 0.8
DRAWER_CLOSED_MAX_M = 0.006
WIPE_FORCE_IN_BAND_MIN = 0.8
WIPE_COVERAGE_MIN = 0.8


@dataclass(frozen=True)
class Verdict:
    """``met``; ``detail``, what was measured (``door 72.0°``); ``failed``, a stable label of
    the unmet condition (for the failure histogram), empty when met."""

    met: bool
    detail: str
    failed: str = ""


def infer_criterion(sequence: Sequence[str], obj: str | None, release_location: str | None,
                    articulation_kinds: dict[str, str], door_sweep_rad: float | None = None) -> dict[str, Any]:
    """The criterion of one GMR operation from its task types, grasped object and release area.

    ``articulation_kinds`` maps the scene's articulation names to ``revolute``/``prismatic``;
    ``door_sweep_rad``, the demonstrated RV-RV sweep (from the model, or a synthetic person's
    ground truth), lowers an opening's threshold to 90 % of it when it is below 60°."""
    types = [t for t in sequence if t not in ("grasp", "release")]
    if "PC-PC" in types:
        return {"kind": "wipe", "object": obj}
    if obj is not None and obj in articulation_kinds:
        closing = bool(types) and types[-1] in ("RV-OR", "PR-OP")
        kind = "door" if articulation_kinds[obj] == "revolute" else "drawer"
        c: dict[str, Any] = {"kind": kind, "articulation": obj, "goal": "closed" if closing else "open"}
        if kind == "door" and not closing and door_sweep_rad is not None:
            need = DOOR_REACHED_SHARE * math.degrees(abs(door_sweep_rad))
            if need < DOOR_OPEN_MIN_DEG:
                c["min_deg"] = round(need, 2)
        return c
    return {"kind": "placed", "object": obj, "area": release_location}


def criterion_for_model(doc: Any, articulation_kinds: dict[str, str]) -> dict[str, Any]:
    """Criteria of every operation of a task-model document (``{"kind": "all", "of": [...]}``
    when it has more than one)."""
    parts = []
    for op in doc.operations:
        grasp = next((t for t in op.tasks if t.type == "grasp"), None)
        release = next((t for t in reversed(op.tasks) if t.type == "release"), None)
        turn = next((t for t in op.tasks if t.type == "RV-RV"), None)
        parts.append(infer_criterion([t.type for t in op.tasks], getattr(grasp.skill, "object", None) if grasp else None,
                                     getattr(release.skill, "location", None) if release else None, articulation_kinds,
                                     getattr(turn.skill, "angle", None) if turn else None))
    return parts[0] if len(parts) == 1 else {"kind": "all", "of": parts}


def describe(c: dict[str, Any]) -> str:
    """One line a person reads: ``door fridge-door ≥ 60°``."""
    k = c["kind"]
    if k == "placed":
        return f"{c['object']} in {c['area']}, tilt < {TILT_MAX_DEG:.0f}°, released"
    if k == "door":
        return f"{c['articulation']} ≥ {c.get('min_deg', DOOR_OPEN_MIN_DEG):.0f}°" if c["goal"] == "open" else f"{c['articulation']} ≤ {DOOR_CLOSED_MAX_DEG:.0f}°"
    if k == "drawer":
        return (f"{c['articulation']} ≥ {DRAWER_OPEN_MIN_FRACTION:.0%} open" if c["goal"] == "open"
                else f"{c['articulation']} ≤ {DRAWER_CLOSED_MAX_M * 1000:.0f} mm from closed")
    if k == "wipe":
        return f"force in band ≥ {WIPE_FORCE_IN_BAND_MIN:.0%}, covered ≥ {WIPE_COVERAGE_MIN:.0%}"
    return " and ".join(describe(p) for p in c["of"])


def judge(c: dict[str, Any], world: dict[str, Any], notes: dict[str, Any]) -> Verdict:
    """Judge the final ``world`` (and the behaviours' ``notes``) of a run against ``c``."""
    k = c["kind"]
    if k == "placed":
        name, area_name = c["object"], c["area"]
        cup, area = world["objects"].get(name), world["areas"].get(area_name)
        if cup is None or area is None:
            return Verdict(False, f"no {name if cup is None else area_name} in the world", "object or area missing")
        inside = Area(name=area_name, center=area["center"], size=area["size"], yaw=area.get("yaw", 0.0)).contains(cup["position"])
        released = not any(name in h["contacts"] for h in world["hands"].values())
        upright = cup["tilt_deg"] < TILT_MAX_DEG
        detail = f"in {area_name} {inside}, tilt {cup['tilt_deg']:.1f}°, released {released}"
        failed = "" if inside and upright and released else (
            f"{name} not in {area_name}" if not inside else f"{name} tilted ≥ {TILT_MAX_DEG:.0f}°" if not upright else f"{name} still in hand")
        return Verdict(inside and upright and released, detail, failed)
    if k == "door":
        deg = math.degrees(world["articulations"][c["articulation"]]["value"])
        if c["goal"] == "open":
            need = float(c.get("min_deg", DOOR_OPEN_MIN_DEG))
            return Verdict(deg >= need, f"door {deg:.1f}°", "" if deg >= need else f"door < {need:.0f}°")
        return Verdict(deg <= DOOR_CLOSED_MAX_DEG, f"door {deg:.1f}°", "" if deg <= DOOR_CLOSED_MAX_DEG else f"door > {DOOR_CLOSED_MAX_DEG:.0f}°")
    if k == "drawer":
        a = world["articulations"][c["articulation"]]
        detail = f"drawer {a['fraction_open'] * 100:.0f} % ({a['value'] * 100:.1f} cm)"
        if c["goal"] == "open":
            ok = a["fraction_open"] >= DRAWER_OPEN_MIN_FRACTION
            return Verdict(ok, detail, "" if ok else f"drawer < {DRAWER_OPEN_MIN_FRACTION:.0%} open")
        ok = a["value"] - a["range"][0] <= DRAWER_CLOSED_MAX_M
        return Verdict(ok, detail, "" if ok else f"drawer > {DRAWER_CLOSED_MAX_M * 1000:.0f} mm open")
    if k == "wipe":
        w = (notes or {}).get("wipe")
        if not w:
            return Verdict(False, "no stroke", "no stroke")
        ok = w["force_in_band"] >= WIPE_FORCE_IN_BAND_MIN and w["coverage"] >= WIPE_COVERAGE_MIN
        failed = "" if ok else ("force out of band" if w["force_in_band"] < WIPE_FORCE_IN_BAND_MIN else "stroke not covered")
        return Verdict(ok, f"force in band {w['force_in_band']:.0%}, covered {w['coverage']:.0%}", failed)
    if k == "all":
        vs = [judge(p, world, notes) for p in c["of"]]
        return Verdict(all(v.met for v in vs), "; ".join(v.detail for v in vs), next((v.failed for v in vs if not v.met), ""))
    raise ValueError(f"unknown criterion kind {k!r}")
