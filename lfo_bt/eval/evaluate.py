"""An evaluation, end to end: plan the trials, run them on the engine, write and show the results.

Two kinds (``EvalConfig``): task-model files, each run on ``trials`` randomized scenes; or
the one-shot loop — ``demos`` synthetic demonstrations per operation, each encoded exactly as
``lfo-bt synth`` + ``lfo-bt encode`` would, and each encoded model run on ``trials`` scenes it
was not shown.  Everything the user can get wrong is checked before Ray starts (bad input:
exit 2, nothing written).  Each finished trial is written at once, so ``resume`` after a
kill runs only what is missing.
"""

from __future__ import annotations

import dataclasses
import hashlib
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

from lfo_bt.errors import BadInput
from lfo_bt.eval.criteria import criterion_for_model, describe, infer_criterion
from lfo_bt.eval.engine import Item, RayEngine
from lfo_bt.eval.output import OutDir
from lfo_bt.eval.specs import DemoSpec, TrialSpec, model_trials, one_shot_demos, one_shot_trials
from lfo_bt.eval.stats import failure_histogram, group_stats

__all__ = ["EvalConfig", "EvalResult", "Plan", "plan", "evaluate", "summarize"]


@dataclass
class EvalConfig:
    models: list[str] = field(default_factory=list)
    operations: list[str] = field(default_factory=list)
    demos: int = 1
    trials: int = 1
    seed: int = 0
    scene: str = "kitchen"
    backend: str = "mujoco"
    backend_options: dict = field(default_factory=dict)  #: for the backend factory (e.g. {"mount": "mobile"})
    max_time_s: float = 120.0  #: robot time a run may take
    timeout_s: float = 300.0  #: wall time a trial may take on its worker
    workers: int | None = None
    address: str | None = None
    out: str = "eval-out"
    resume: bool = False
    video_failures: bool = False
    #: explicit scene seeds for the trials of each model, instead of derived ones (to
    #: reproduce ``lfo-bt run --randomize --seed S`` for S in the list; model mode only)
    scene_seeds: list[int] | None = None
    #: explicit synth seeds of the demonstrations (one-shot mode; instead of ``demos``
    #: derived ones): demonstration S is run on scenes S+1 … S+trials
    demo_seeds: list[int] | None = None


@dataclass
class Plan:
    config: EvalConfig
    one_shot: bool
    run_config: dict[str, Any]  #: what run.json holds (and a resume must match)
    trials: list[TrialSpec] = field(default_factory=list)  #: model mode
    demos: list[DemoSpec] = field(default_factory=list)  #: one-shot mode
    order: list[str] = field(default_factory=list)  #: every trial id, in plan order
    criteria: dict[str, str] = field(default_factory=dict)  #: group → criterion, described


@dataclass
class EvalResult:
    records: list[dict[str, Any]]
    rows: list[dict[str, Any]]
    failures: list[Any]
    summary: dict[str, Any]
    out: Path


def _articulation_kinds(env: Any) -> dict[str, str]:
    return {a.name: a.kind for a in env.articulations}


def plan(cfg: EvalConfig) -> Plan:
    """Check the configuration and lay out every trial; raises :class:`BadInput`."""
    from lfo_bt.decoder.execute import preflight
    from lfo_bt.eval.core import load_environment
    from lfo_bt.model.taskmodel import load_task_model
    from lfo_bt.plugins import get_registry

    if bool(cfg.models) == bool(cfg.operations):
        raise BadInput("lfo-bt eval", "give task-model files, or --one-shot OPERATION…, not both and not neither")
    for flag, v in (("--trials", cfg.trials), ("--demos", cfg.demos)):
        if v < 1:
            raise BadInput(flag, f"must be ≥ 1 (got {v})")
    if cfg.workers is not None and cfg.workers < 1:
        raise BadInput("--workers", f"must be ≥ 1 (got {cfg.workers})")
    if cfg.address is not None and not (cfg.address.startswith("ray://") and ":" in cfg.address[6:]):
        raise BadInput("--address", f"{cfg.address!r} is not ray://HOST:PORT")
    if not cfg.timeout_s > 0 or not cfg.max_time_s > 0:
        raise BadInput("--timeout" if not cfg.timeout_s > 0 else "--max-time", "must be > 0 s")
    get_registry().backend(cfg.backend)  # unknown backend: exit 2 now, not in every worker
    env = load_environment(cfg.scene)
    kinds = _articulation_kinds(env)
    base = {"seed": cfg.seed, "scene": cfg.scene, "backend": cfg.backend, "trials": cfg.trials, "max_time_s": cfg.max_time_s,
            **({"backend_options": dict(cfg.backend_options)} if cfg.backend_options else {})}
    if cfg.scene_seeds is not None and not cfg.models:
        raise BadInput("scene_seeds", "explicit scene seeds are for task-model files only")
    if cfg.models:
        models, seen = [], set()
        for path in cfg.models:
            doc = load_task_model(path)  # malformed: BadInput naming the file and the JSON path
            preflight(doc, env, path)
            text = Path(path).read_text()
            group = Path(path).stem
            if group in seen:
                group = path
            seen.add(group)
            models.append((group, path, text, criterion_for_model(doc, kinds)))
        specs = model_trials(models, cfg.trials, cfg.seed, cfg.scene, cfg.max_time_s)
        if cfg.scene_seeds is not None:
            if len(cfg.scene_seeds) != cfg.trials:
                raise BadInput("scene_seeds", f"{len(cfg.scene_seeds)} seeds for {cfg.trials} trials")
            specs = [dataclasses.replace(s, scene_seed=int(cfg.scene_seeds[s.trial])) for s in specs]
            base["scene_seeds"] = list(cfg.scene_seeds)
        run_cfg = {"mode": "models", **base, "models": [{"group": g, "path": p, "sha256": hashlib.sha256(t.encode()).hexdigest()} for g, p, t, _ in models]}
        return Plan(cfg, False, run_cfg, trials=specs, order=[s.id for s in specs], criteria={g: describe(c) for g, _, _, c in models})
    from lfo_bt.eval.core import OPERATIONS

    unknown = [op for op in cfg.operations if op not in OPERATIONS]
    if unknown:
        raise BadInput("--one-shot", f"unknown operation(s) {', '.join(unknown)}; known: {', '.join(OPERATIONS)}")
    if len(set(cfg.operations)) != len(cfg.operations):
        raise BadInput("--one-shot", "an operation is named twice")
    if cfg.demo_seeds is not None:
        if not cfg.demo_seeds or len(set(cfg.demo_seeds)) != len(cfg.demo_seeds) or min(cfg.demo_seeds) < 0:
            raise BadInput("--demo-seeds", "give distinct seeds ≥ 0")
        cfg = dataclasses.replace(cfg, demos=len(cfg.demo_seeds))
        base["demo_seeds"] = list(cfg.demo_seeds)
    demos = one_shot_demos(list(cfg.operations), cfg.demos, cfg.seed, cfg.scene, cfg.demo_seeds)
    order = [s.id for d in demos for s in one_shot_trials(d, "", "", {}, cfg.trials, cfg.seed, cfg.max_time_s)]
    run_cfg = {"mode": "one-shot", **base, "operations": list(cfg.operations), "demos": cfg.demos}
    return Plan(cfg, True, run_cfg, demos=demos, order=order)


def _lost_trials(demo: DemoSpec, cfg: EvalConfig, node: str, reason: str, truth: dict[str, Any] | None) -> list[dict[str, Any]]:
    """The records of a demonstration's trials that never ran because it was not encoded."""
    return [{**s.public(), "outcome": "failure", "run_outcome": "not encoded", "criterion_met": False, "judged": "",
             "failing_node": node, "reason": reason, "run_reason": reason, "timing": {}, "truth": truth}
            for s in one_shot_trials(demo, "", "", {}, cfg.trials, cfg.seed, cfg.max_time_s)]


def summarize(p: Plan, records: list[dict[str, Any]], engine_info: dict[str, Any], wall_s: float) -> tuple[dict[str, Any], list[dict[str, Any]], list[Any]]:
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(r["group"], []).append(r)
    crit = dict(p.criteria)
    for r in records:
        if r.get("criterion") and r["group"] not in crit:
            crit[r["group"]] = describe(r["criterion"])
    names = list(dict.fromkeys([i.split("/")[0] for i in p.order]))
    rows = [group_stats(g, groups.get(g, []), crit.get(g, "")).as_dict() for g in names]
    hist = failure_histogram(records)
    n = len(records)
    ok = sum(r["outcome"] == "success" for r in records)
    summary = {
        "config": p.run_config,
        "engine": engine_info,
        "wall_s": round(wall_s, 3),
        "trials": {"planned": len(p.order), "finished": n, "successes": ok, "retried": sum(bool(r.get("retried")) for r in records)},
        "groups": rows,
        "failures": [asdict(h) for h in hist],
    }
    return summary, rows, hist


def evaluate(cfg: EvalConfig, stream: TextIO | None = None, live: bool | None = None, quiet: bool = False,
             on_dispatch: Callable[[Item, int | None], None] | None = None) -> EvalResult:
    """Plan, run and report an evaluation (the library face of ``lfo-bt eval``)."""
    from lfo_bt.eval import plots
    from lfo_bt.eval.display import EvalDisplay, failure_table, summary_table

    p = plan(cfg)
    cfg = p.config  # as planned (--demo-seeds sets the number of demonstrations)
    out = OutDir(cfg.out)
    done = out.prepare(p.run_config, cfg.resume)
    done = {k: v for k, v in done.items() if k in set(p.order)}
    records: dict[str, dict[str, Any]] = dict(done)
    rank = {k: i for i, k in enumerate(p.order)}

    def flush() -> None:
        out.write_trials(sorted(records.values(), key=lambda r: rank[r["id"]]))

    if p.one_shot:
        todo_demos = [d for d in p.demos if any(i not in records for i in _demo_ids(d, cfg))]
        items = [Item("encode", d) for d in todo_demos]
    else:
        items = [Item("trial", s) for s in p.trials if s.id not in records]
    todo = len(p.order) - len(records)
    t0 = time.perf_counter()
    engine_info: dict[str, Any] = {"address": cfg.address or "local", "workers": 0, "replaced": 0}
    shown = EvalDisplay(len(p.order), done=len(records), successes=sum(r["outcome"] == "success" for r in records.values()),
                        stream=stream, live=live, quiet=quiet)
    if done:
        shown.note(f"resuming: {len(done)} of {len(p.order)} trials already done in {out.path}")
    if items:
        engine = RayEngine(workers=cfg.workers, address=cfg.address, timeout_s=cfg.timeout_s, backend=cfg.backend,
                           backend_options=cfg.backend_options, on_dispatch=on_dispatch)
        with engine:
            loads = [s.info["load_s"] for s in engine.slots if s.info]
            engine_info.update(workers=engine.workers, worker_load_s=round(max(loads), 3) if loads else None,
                               start_s=round(time.perf_counter() - t0, 3))
            out.start(p.run_config)  # only now: a Ray that did not start leaves nothing behind
            shown.note(f"Ray: {'cluster ' + cfg.address if cfg.address else 'local instance'}, {engine.workers} worker(s) "
                       f"(loaded in {max(loads) if loads else 0:.1f} s); {todo} trial(s) to run")

            def on_result(item: Item, result: dict[str, Any]) -> list[Item]:
                if item.kind == "encode":
                    return _encoded(item.payload, result)
                if item.video:  # a failed trial run again with the camera on
                    rec = records[result["id"]]
                    data = result.pop("video_mp4", None)
                    if data:
                        rec["video"] = out.write_video(rec["id"], data)
                        rec["video_outcome"] = result["outcome"]
                    flush()
                    return []
                result.pop("video_mp4", None)
                records[result["id"]] = result
                flush()
                shown.trial(result)
                if cfg.video_failures and result["outcome"] != "success" and result["failing_node"] != "(engine)":
                    return [Item("trial", item.payload, video=True)]
                return []

            def _encoded(demo: DemoSpec, result: dict[str, Any]) -> list[Item]:
                truth = result.get("truth")
                if "error" in result:
                    node = "(engine)" if result.get("lost") else "encode"
                    for rec in _lost_trials(demo, cfg, node, result["error"].splitlines()[0][:300], truth):
                        if rec["id"] not in records:
                            records[rec["id"]] = rec
                            shown.trial(rec)
                    flush()
                    return []
                path = out.write_model(f"{demo.operation}-d{demo.demo:02d}", result["model_text"])
                sweep = ((truth.get("skills") or {}).get("RV-RV") or {}).get("angle")  # the person's RV-RV, as RV-RV's postcondition reads it
                crit = infer_criterion(truth["sequence"], truth["object"], truth["release_location"], kinds, sweep)
                specs = one_shot_trials(demo, path, result["model_text"], crit, cfg.trials, cfg.seed, cfg.max_time_s)
                return [Item("trial", s) for s in specs if s.id not in records]

            from lfo_bt.eval.core import load_environment

            kinds = _articulation_kinds(load_environment(cfg.scene))
            t_run = time.perf_counter()
            with shown:
                engine.run(items, on_result)
            engine_info["run_s"] = round(time.perf_counter() - t_run, 3)  # the trials themselves, engine start excluded
            engine_info["replaced"] = engine.replaced
    else:
        out.start(p.run_config)
    recs = sorted(records.values(), key=lambda r: rank[r["id"]])
    summary, rows, hist = summarize(p, recs, engine_info, time.perf_counter() - t0)
    summary["files"] = ["run.json", "trials.jsonl", "summary.json", "summary.csv", "success_rate.png", "durations.png", "failure_reasons.png"]
    out.write_png("success_rate.png", plots.success_rate_png(rows))
    out.write_png("durations.png", plots.durations_png(recs))
    out.write_png("failure_reasons.png", plots.failure_reasons_png(hist))
    out.write_summary(summary, rows)
    if not quiet:
        shown.console.print(summary_table(rows, p.one_shot))
        if hist:
            shown.console.print(failure_table(hist))
        retried = [r for r in recs if r.get("retried")]
        for r in retried:
            shown.console.print(f"retried: {r['id']} ({r['retried']}; attempt {r['attempts']} → {r['outcome']})", markup=False)
        shown.console.print(f"wrote {out.path}/: trials.jsonl, summary.json, summary.csv, success_rate.png, durations.png, failure_reasons.png"
                            + (", videos/" if any(r.get("video") for r in recs) else "") + (", models/" if p.one_shot else ""), markup=False)
    return EvalResult(recs, rows, hist, summary, out.path)


def _demo_ids(d: DemoSpec, cfg: EvalConfig) -> list[str]:
    return [s.id for s in one_shot_trials(d, "", "", {}, cfg.trials, cfg.seed, cfg.max_time_s)]
