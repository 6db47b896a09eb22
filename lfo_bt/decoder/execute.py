"""Run a task model on a backend, end to end: the library face of ``lfo-bt run``.

:func:`preflight` refuses a model the scene cannot mean (an area or object it does not
have) before anything moves; :func:`execute` builds the tree, runs it under the live
display, and returns the result with the JSON report.
"""

from __future__ import annotations

import dataclasses

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS

from lfo_bt.decoder.builder import build_tree
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.decoder.display import TreeDisplay
from lfo_bt.decoder.monitor import TreeMonitor
from lfo_bt.decoder.report import build_report
from lfo_bt.decoder.runner import RunResult, run_tree
from lfo_bt.decoder.site import on_site
from lfo_bt.errors import BadInput
from lfo_bt.model.display import describe
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.scene_bounds import point_problems
from lfo_bt.model.taskmodel import TaskModelDocument
from lfo_bt.perception import last_true_world, true_world
from lfo_bt.scene import load_environment

__all__ = ["preflight", "world_report", "Execution", "execute"]


def preflight(doc: TaskModelDocument, env: EnvironmentModel, source: str = "task model") -> None:
    """Every area, object and articulation the model names exists in the scene, and every
    world point it names lies in the scene (:mod:`lfo_bt.model.scene_bounds`)."""
    areas = {a.name for a in env.areas}
    things = {o.name for o in env.objects} | {a.name for a in env.articulations}
    problems = []
    for i, op in enumerate(doc.operations):
        for j, t in enumerate(op.tasks):
            loc = getattr(t.skill, "location", None)
            if loc is not None and loc not in areas:
                problems.append((f"operations[{i}].tasks[{j}].skill.location", f"no area {loc!r} in scene {env.scene!r}; areas: {', '.join(sorted(areas))}"))
            obj = getattr(t.skill, "object", None)  # a grasp's, or a non-prehensile task's
            if isinstance(obj, str) and obj not in things:
                problems.append((f"operations[{i}].tasks[{j}].skill.object", f"no object {obj!r} in scene {env.scene!r}; objects: {', '.join(sorted(things))}"))
    if doc.scene and doc.scene != env.scene:
        problems.append(("scene", f"the model was taught in scene {doc.scene!r}, not {env.scene!r}"))
    problems += point_problems(doc, env)
    if problems:
        raise BadInput(source, problems)


def world_report(backend: Any) -> dict[str, Any]:
    """The final world state in the report's shape (see :mod:`lfo_bt.decoder.report`)."""
    w = true_world(backend)  # ground truth, not what a noisy perception saw (lfo_bt.perception)
    env = backend.environment
    return {
        "time": w.time,
        "objects": {n: {"position": p.position, "quaternion": p.quaternion, "tilt_deg": p.tilt * 57.29577951308232} for n, p in w.objects.items()},
        "articulations": {n: {"kind": a.kind, "value": a.value, "range": a.range, "fraction_open": a.fraction_open} for n, a in w.articulations.items()},
        "areas": {a.name: {"center": a.center, "size": a.size, "yaw": a.yaw} for a in env.areas},
        "hands": {s: {"force": h.force, "contacts": sorted(h.bodies), "closure": h.closure} for s, h in w.hands.items()},
        **({"base": {"mount": w.base.mount, "pose": w.base.pose, "velocity": w.base.velocity}} if w.base is not None else {}),
    }


#: An object's path is counted in steps of at least this [m], so contact jitter (tens of µm
#: per control period) does not add up to a distance it never went.
TRAVEL_STEP_M = 0.002


class ObjectTravel:
    """How far each free object went during a run, measured from the simulation every control
    period: ``start`` and the length of its path (in :data:`TRAVEL_STEP_M` steps).  Lets a
    test or an evaluator check what happened to an object between reset and the end — a wiped
    sponge that slid along its stroke — without trusting what a behaviour says it did."""

    def __init__(self, world: Any):
        self.start = {n: np.asarray(o.position, float) for n, o in world.objects.items()}
        self._last = {n: p.copy() for n, p in self.start.items()}
        self.path_m = {n: 0.0 for n in self.start}

    def update(self, world: Any) -> None:
        for n, o in world.objects.items():
            if n not in self._last:
                continue
            p = np.asarray(o.position, float)
            d = float(np.linalg.norm(p - self._last[n]))
            if d >= TRAVEL_STEP_M:
                self.path_m[n] += d
                self._last[n] = p

    def report(self) -> dict[str, dict[str, Any]]:
        return {n: {"start": self.start[n], "path_m": self.path_m[n]} for n in self.start}



def nominal_environment(doc: TaskModelDocument) -> EnvironmentModel | None:
    """The nominal layout of the scene ``doc`` was taught in (its coordinates' frame), or None
    when the model names no scene or that scene is not installed here (then the model is used
    as written: its coordinates are this site's)."""
    if not doc.scene:
        return None
    try:
        return load_environment(doc.scene)
    except BadInput:  # an unknown scene (UnknownPlugin is a BadInput): nothing to map from
        return None


@dataclass
class Execution:
    result: RunResult
    report: dict[str, Any]
    context: DecoderContext
    monitor: TreeMonitor


def _task_force(task: Any, forces: dict[int, Any], override: float | None) -> dict[str, Any]:
    """``{"force": {...}}`` for a task whose skill has a force: what its behaviour recorded
    (demonstrated, commanded, measured, limit), or — a task that never ran — the demonstrated
    and commanded force with nothing measured.  ``{}`` for a skill without a force."""
    rec = forces.get(id(task))
    if rec is not None:
        return {"force": dataclasses.asdict(rec)}
    if not hasattr(task.skill, "force"):
        return {}
    demo = float(task.skill.force)
    return {"force": {"meaning": None, "demonstrated_N": demo, "commanded_N": override if override is not None else demo,
                      "measured_N": None, "limit_N": None, "within": None}}


def execute(
    doc: TaskModelDocument,
    backend: Any,
    force: float | None = None,
    display: str = "auto",  # auto | live | lines | quiet
    max_time: float = 120.0,
    realtime: bool = False,
    on_cycle: Callable[[DecoderContext], None] | None = None,
    source: str = "task model",
    stream: Any = None,
    registry: Any = None,
    posture_weight: float = 0.1,
    interrupt: Callable[[], str | None] | None = None,
) -> Execution:
    """Run ``doc`` on a freshly reset ``backend``; never raises for a robot failure.

    ``on_cycle(context)`` is called after every control period (a viewer's sync, a test's
    disturbance); ``registry`` overrides the installed plugins (tests); ``interrupt()``,
    polled every control period, stops the run with a ruckig brake and outcome
    ``"interrupted"`` when it returns a reason (``lfo-bt run`` on SIGINT / SIGTERM)."""
    preflight(doc, backend.environment, source)
    doc, site, site_motions = on_site(doc, backend.environment, nominal_environment(doc))
    travel: ObjectTravel | None = None

    def cycle(ctx: DecoderContext) -> None:  # the world is built every cycle anyway (joint limits)
        if travel is not None:
            travel.update(last_true_world(backend, ctx.world()))
        if on_cycle is not None:
            on_cycle(ctx)

    context = DecoderContext(backend, force_override=force, on_cycle=cycle, posture_weight=posture_weight)
    context.site_motions = site_motions
    if site:
        context.notes["site"] = site
    context.posture_watch.index_tasks(doc)  # report.posture names each task's place (lfo-bt show --report)
    root = build_tree(doc, context, registry)
    root.setup_with_descendants()
    monitor = TreeMonitor(root, annotate=context.posture_watch.annotation)  # the posture beside each task
    live = {"auto": None, "live": True, "lines": False, "quiet": False}[display]
    travel = ObjectTravel(last_true_world(backend, context.world()))
    with TreeDisplay(monitor, stream=stream, live=live, quiet=display == "quiet") as shown:
        result = run_tree(root, context, monitor, max_time=max_time, realtime=realtime, interrupt=interrupt)
    if display != "quiet":
        print(f"{result.outcome.upper()}" + (f": {result.reason}" if result.reason else ""), file=shown.stream)
    world = world_report(backend)
    forces = context.notes.pop("forces", {})  # id(task) → ForceRecord (lfo_bt.skills.force.record_force)
    for name, moved in travel.report().items():
        world["objects"].setdefault(name, {}).update(moved)
    report = build_report(
        result,
        monitor,
        world,
        planned=[{"what": w, "toppra_s": d, "executed_s": e} for w, d, e in context.planned],
        notes=context.notes,
        retargeted=context.retargeted,
        failures=[{"node": n, "reason": r} for n, r in context.failures],
        safety={
            "max_limit_violation_rad": context.max_limit_violation,
            "worst_joint": context.worst_joint,
            "final_joint_speed_max": float(np.max(np.abs([backend.world().joint_velocities[n] for n in CONTROLLED_JOINTS]))),
        },
    )
    report["posture"] = context.posture_watch.report(context.posture_targeted, context.posture_infeasible)
    report["tasks"] = [  # what each task was asked to do, in its skill model's own units
        {"operation": i, "type": t.type, "skill": dict(describe(t.skill)), **_task_force(t, forces, force)}
        for i, op in enumerate(doc.operations) for t in op.tasks
    ]
    backend_report = getattr(backend, "report", None)
    if callable(backend_report):  # a hardware backend's link and safety figures
        report["backend"] = backend_report()
    return Execution(result, report, context, monitor)
