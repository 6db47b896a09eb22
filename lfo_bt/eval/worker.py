"""What one worker process does: load the simulator, the kinematics and the models once, then
run trial after trial on a reset of the same backend.

:class:`TrialRunner` is plain Python (no Ray): the Ray actor of :mod:`lfo_bt.eval.engine`
wraps it, and anything else (a test, a profiler) can drive it directly.  A backend is built
once per scene and reset per trial with the trial's seed — the MuJoCo backend's reset moves
furniture and objects exactly as a fresh build with that seed would — and task models are
validated once per distinct text.  A robot failure is a result, not an exception; a bug in a
behaviour is caught and reported as the trial's failure, so one bad trial does not take the
worker down.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

from lfo_bt.eval.criteria import judge
from lfo_bt.eval.specs import DemoSpec, TrialSpec
from lfo_bt.perception import with_perception_noise

__all__ = ["TrialRunner", "trial_record", "world_summary"]


def world_summary(world: dict[str, Any]) -> dict[str, Any]:
    """The final world state as a trial record keeps it (what every criterion reads)."""
    return {
        "objects": {n: {"position": o["position"], "tilt_deg": round(o["tilt_deg"], 3)} for n, o in world["objects"].items()},
        "articulations": {n: {"kind": a["kind"], "value": a["value"], "range": a["range"], "fraction_open": a["fraction_open"]}
                          for n, a in world["articulations"].items()},
        "areas": world["areas"],
        "hands": {s: {"contacts": h["contacts"], "force": round(h["force"], 3)} for s, h in world["hands"].items()},
    }


def trial_record(spec: TrialSpec, report: dict[str, Any], trial_wall_s: float) -> dict[str, Any]:
    """A trial's line in ``trials.jsonl``, from the run's JSON report: outcome, the failing node
    and its reason, timing, the world-state summary, and the verdict of its criterion."""
    world = world_summary(report["world"])
    notes = report.get("notes", {})
    verdict = judge(spec.criterion, world, notes)
    ran_ok = report["outcome"] == "success"
    failures = report.get("failures") or []
    if not ran_ok:
        node, reason = (failures[0]["node"], failures[0]["reason"]) if failures else ("tree", report["reason"])
    elif not verdict.met:
        node, reason = "criterion", verdict.failed
    else:
        node, reason = "", ""
    t = report["timing"]
    return {
        **spec.public(),
        "outcome": "success" if ran_ok and verdict.met else "failure",
        "run_outcome": report["outcome"],
        "criterion_met": verdict.met,
        "judged": verdict.detail,
        "failing_node": node,
        "reason": reason,
        "run_reason": report["reason"],
        "timing": {"robot_s": t["sim_time"], "run_wall_s": t["wall_time"], "trial_wall_s": round(trial_wall_s, 4),
                   "realtime_factor": t["realtime_factor"], "tick_ms_median": t["tick_ms"]["median"], "cycles": t["cycles"]},
        "world": world,
        "notes": notes,
        "planned": report.get("planned", []),
        "retargeted": report.get("retargeted", []),
    }


class TrialRunner:
    """One worker's state: the backends (one per scene), the parsed models, the registry."""

    def __init__(self, backend: str = "mujoco", warm_scene: str | None = "kitchen", backend_options: dict[str, Any] | None = None):
        os.environ.setdefault("MUJOCO_GL", "egl")
        from lfo_bt.plugins import get_registry

        self.registry = get_registry()
        self.factory = self.registry.backend(backend)
        self.backend_options = dict(backend_options or {})  #: passed to the backend factory (e.g. mount)
        self.backends: dict[str, Any] = {}
        self.docs: dict[str, Any] = {}
        self.worker = f"{socket.gethostname()}:{os.getpid()}"
        t0 = time.perf_counter()
        if warm_scene is not None:
            self._backend(warm_scene, 0)
            from lfo_bt.motion.kinematics import shared_kinematics

            shared_kinematics()  # the slim URDF and placo's model, once per process
            from lfo_bt.motion.timing import preload

            preload().join()  # toppra, once per process, not in the first trial's real-time factor
        self.load_s = time.perf_counter() - t0

    def ready(self) -> dict[str, Any]:
        """Who and where this worker is, once everything is loaded (the engine waits for it)."""
        return {"pid": os.getpid(), "worker": self.worker, "load_s": self.load_s}

    def _backend(self, scene: str, seed: int) -> Any:
        """The scene's backend, reset to ``seed``.  It is always *built* with seed 0 and then
        reset, so a trial's result never depends on which trials its worker ran before.

        (A fresh ``lfo-bt run --seed S`` builds with S; MuJoCo derives a few compile-time
        constants from the build's initial object poses, so the two agree in outcome but can
        differ in the last bits of the world state.)"""
        b = self.backends.get(scene)
        # the scene's variation by name (e.g. "kitchen"), or the mount's own (``--randomize`` alone)
        randomize = self.backend_options.get("variation") or True
        if b is None:
            opts = dict(self.backend_options)
            sigma = opts.pop("perception_noise", None)  # not the factory's: a wrapper of any backend (lfo_bt.perception)
            opts.pop("variation", None)
            b = self.factory(scene, seed=0, randomize=randomize, **opts)
            b = self.backends[scene] = with_perception_noise(b, sigma, seed=0)
        b.reset(seed, randomize)
        return b

    def _doc(self, text: str, source: str) -> Any:
        key = hashlib.sha256(text.encode()).hexdigest()
        if key not in self.docs:
            from lfo_bt.model.taskmodel import validate_document

            self.docs[key] = validate_document(json.loads(text), source=source, registry=self.registry)
        return self.docs[key]

    def run_trial(self, spec: TrialSpec, video: bool = False) -> dict[str, Any]:
        """Run one trial; returns its record (and, with ``video``, the MP4's bytes under ``video_mp4``)."""
        from lfo_bt.decoder import execute

        t0 = time.perf_counter()
        doc = self._doc(spec.model_text, spec.model)
        backend = self._backend(spec.scene, spec.scene_seed)
        mp4 = None
        if video:
            mp4 = Path(tempfile.mkdtemp(prefix="lfo-eval-")) / "trial.mp4"
            backend.start_recording(mp4)
        try:
            ex = execute(doc, backend, display="quiet", max_time=spec.max_time_s, source=spec.model)
        except Exception as exc:  # a behaviour's bug: the trial fails, the worker lives on
            self.backends.pop(spec.scene, None)  # its state is unknown: build afresh next time
            try:
                backend.close()
            finally:
                if mp4 is not None:
                    mp4.unlink(missing_ok=True)
                    mp4.parent.rmdir()
            return {**spec.public(), "outcome": "failure", "run_outcome": "error", "criterion_met": False, "judged": "",
                    "failing_node": "(error)", "reason": f"{type(exc).__name__}: {exc}",
                    "run_reason": traceback.format_exc(limit=4)[-600:],
                    "timing": {"trial_wall_s": round(time.perf_counter() - t0, 4)}, "worker": self.worker}
        if video:
            backend.stop_recording()
        rec = trial_record(spec, ex.report, time.perf_counter() - t0)
        rec["worker"] = self.worker
        if mp4 is not None:
            rec["video_mp4"] = mp4.read_bytes() if mp4.exists() else None
            mp4.unlink(missing_ok=True)
            mp4.parent.rmdir()
        return rec

    def encode(self, demo: DemoSpec) -> dict[str, Any]:
        """Synthesize and encode one demonstration, as ``lfo-bt synth`` then ``lfo-bt encode`` do.

        Returns ``{"model_text", "truth"}``, or ``{"error"}`` with why the encoder refused it."""
        from lfo_bt.encoder.pipeline import encode_demonstration
        from lfo_bt.encoder.recording import read_recording
        from lfo_bt.errors import LfoError
        from lfo_bt.eval.core import load_environment, synthesize
        from lfo_bt.model.taskmodel import dump_document

        t0 = time.perf_counter()
        env = load_environment(demo.scene)
        syn = synthesize(demo.operation, env, seed=demo.demo_seed)
        truth = {k: syn.truth.get(k) for k in ("operation", "sequence", "object", "hand", "grasp_location", "release_location", "instruction",
                                               "skills", "articulation_travel")}
        with tempfile.TemporaryDirectory(prefix="lfo-eval-") as tmp:
            path = Path(tmp) / f"{demo.operation}-d{demo.demo:02d}.json"
            path.write_text(json.dumps(syn.recording, separators=(",", ":")))
            try:
                enc = encode_demonstration(read_recording(path, env), env, registry=self.registry, source=f"synth {demo.operation} --seed {demo.demo_seed}")
            except LfoError as exc:
                return {"error": str(exc), "truth": truth, "encode_s": time.perf_counter() - t0, "worker": self.worker}
        return {"model_text": dump_document(enc.document), "truth": truth, "encode_s": time.perf_counter() - t0, "worker": self.worker}
