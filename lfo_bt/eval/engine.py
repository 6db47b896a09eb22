"""The distributed engine: a pool of Ray actors, each a :class:`~lfo_bt.eval.worker.TrialRunner`.

Why actors and not plain tasks: a trial takes a second or two of simulation, while building
MuJoCo's scene, placo's model and the plugin registry takes about as long again; an actor
keeps all of that loaded for the life of its worker process.

One code path for both places Ray can run: ``address=None`` starts a local instance with
``workers`` CPUs (token authentication off, ``RAY_AUTH_MODE=disabled``, because nothing
outside this machine can reach it); ``address="ray://HOST:PORT"`` joins a cluster through
Ray Client (the cluster's own authentication applies, and its nodes need lfo-bt installed —
models travel as text and results, videos included, come back as data, so no shared
filesystem is needed).

Scheduling is pull-based: a free actor takes the next item.  Every item has a wall-clock
timeout; a timed-out item fails (its actor is killed and replaced), and an item whose worker
*died* under it is run once more on a fresh actor — the record says so (``attempts``,
``retried``).  A worker that dies twice on the same item fails it.
"""

from __future__ import annotations

import logging
import os
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from lfo_bt.errors import BadInput

__all__ = ["Item", "RayEngine", "EngineError"]

log = logging.getLogger("lfo_bt.eval.engine")


class EngineError(BadInput):
    """Ray could not be started or reached (a wrong ``--address``, a cluster without lfo-bt),
    or a worker could not start: reported like bad input (exit 2), with Ray's own words."""

    def __init__(self, message: str, source: str = "lfo-bt eval"):
        super().__init__(source, message)


@dataclass
class Item:
    """One unit of work: ``kind`` is ``"trial"`` (``payload`` a TrialSpec) or ``"encode"``
    (a DemoSpec); ``video`` asks the trial for an MP4."""

    kind: str
    payload: Any
    video: bool = False
    attempts: int = 0
    retried: str = ""  #: why the first attempt was lost (the worker died)


@dataclass
class _Slot:
    actor: Any
    ready: Any  #: ObjectRef of the actor's ready() call
    info: dict[str, Any] | None = None


@dataclass
class _Flight:
    slot: int
    item: Item
    started: float
    pid: int | None = None


@dataclass
class RayEngine:
    """``workers`` actors (default: the local cores, or the cluster's CPUs); ``timeout_s`` per item."""

    workers: int | None = None
    address: str | None = None
    timeout_s: float = 300.0
    backend: str = "mujoco"
    backend_options: dict = field(default_factory=dict)  #: for the backend factory (e.g. {"mount": "mobile"})
    #: called as ``on_dispatch(item, pid)`` when an item starts on a worker (tests, tracing)
    on_dispatch: Callable[[Item, int | None], None] | None = None
    started_ray: bool = field(default=False, init=False)
    slots: list[_Slot] = field(default_factory=list, init=False)
    replaced: int = field(default=0, init=False)

    # --- life cycle -----------------------------------------------------------------------
    def start(self) -> "RayEngine":
        try:
            import ray
        except ImportError:
            raise EngineError("needs Ray: pip install 'lfo-bt[eval]'") from None

        if not ray.is_initialized():
            opts: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.ERROR}
            if self.address is None:
                os.environ.setdefault("RAY_AUTH_MODE", "disabled")  # a local instance only this machine can reach
                opts["num_cpus"] = self.workers or os.cpu_count() or 1
            try:
                ray.init(address=self.address, **opts)
            except Exception as exc:  # unreachable cluster, bad address, no client extras …
                raise EngineError(f"cannot start Ray ({self.address or 'a local instance'}): {type(exc).__name__}: {str(exc)[:400]}",
                                  "--address" if self.address else "lfo-bt eval") from None
            self.started_ray = True
        if self.workers is None:
            self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        from lfo_bt.eval.worker import TrialRunner

        self._actor_class = ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(TrialRunner)
        self.slots = [self._new_slot() for _ in range(self.workers)]
        for i, s in enumerate(self.slots):
            try:
                s.info = ray.get(s.ready, timeout=max(self.timeout_s, 60.0))
            except Exception as exc:
                self.stop()
                raise EngineError(f"worker {i} did not start: {type(exc).__name__}: {str(exc)[:400]}") from None
        return self

    def _new_slot(self) -> _Slot:
        actor = self._actor_class.remote(self.backend, "kitchen", self.backend_options)
        return _Slot(actor, actor.ready.remote())

    def stop(self) -> None:
        import ray

        for s in self.slots:
            try:
                ray.kill(s.actor)
            except Exception:  # already dead
                pass
        self.slots = []
        if self.started_ray:
            ray.shutdown()
            self.started_ray = False

    def __enter__(self) -> "RayEngine":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    def worker_pids(self) -> list[int | None]:
        return [s.info["pid"] if s.info else None for s in self.slots]

    # --- running --------------------------------------------------------------------------
    def _pid(self, slot: _Slot) -> int | None:
        import ray

        if slot.info is None:
            try:
                slot.info = ray.get(slot.ready, timeout=self.timeout_s)
            except Exception:
                return None
        return slot.info["pid"]

    def _replace(self, i: int) -> None:
        """Kill slot ``i``'s actor and start a new one; it takes work once it is ready."""
        import ray

        try:
            ray.kill(self.slots[i].actor)
        except Exception:
            pass
        self.slots[i] = self._new_slot()
        self.replaced += 1

    def run(self, items: list[Item], on_result: Callable[[Item, dict[str, Any]], list[Item] | None]) -> None:
        """Run ``items``; ``on_result(item, result)`` gets each result on the driver (in
        completion order) and may return more items to run (a demonstration's trials).

        A replacement worker takes no item until it has loaded, so its start-up never counts
        against an item's timeout."""
        import ray
        from ray.exceptions import ActorDiedError, ActorUnavailableError, RayActorError, RayTaskError, WorkerCrashedError

        died = (RayActorError, ActorDiedError, ActorUnavailableError, WorkerCrashedError)
        pending: deque[Item] = deque(items)
        idle = list(range(len(self.slots)))
        flights: dict[Any, _Flight] = {}
        starting: dict[Any, int] = {}  #: ready() of a replacement worker → its slot

        def finish(item: Item, result: dict[str, Any]) -> None:
            more = on_result(item, result) or []
            pending.extendleft(reversed(more))  # a demonstration's trials go next

        def replace(i: int) -> None:
            self._replace(i)
            starting[self.slots[i].ready] = i

        def lost(f: _Flight, reason: str, node: str = "(engine)") -> dict[str, Any]:
            return _engine_failure(f.item, reason, node)

        while pending or flights:
            while idle and pending:
                i, item = idle.pop(0), pending.popleft()
                item.attempts += 1
                slot = self.slots[i]
                ref = (slot.actor.run_trial.remote(item.payload, item.video) if item.kind == "trial"
                       else slot.actor.encode.remote(item.payload))
                flights[ref] = _Flight(i, item, time.perf_counter())
                if self.on_dispatch is not None:
                    self.on_dispatch(item, self._pid(slot))
            if not flights and not starting:
                raise EngineError("no worker left to run the remaining items")
            now = time.perf_counter()
            wait_s = min([f.started + self.timeout_s - now for f in flights.values()] + [1.0])
            ready, _ = ray.wait(list(flights) + list(starting), num_returns=1, timeout=max(0.01, wait_s))
            for ref in ready:
                if ref in starting:
                    i = starting.pop(ref)
                    try:
                        self.slots[i].info = ray.get(ref)
                        idle.append(i)
                    except Exception as exc:  # the replacement did not start: try once more
                        log.warning("replacement worker %d did not start (%s)", i, type(exc).__name__)
                        if self.replaced < 2 * len(self.slots) + 10:
                            replace(i)
                    continue
                f = flights.pop(ref)
                try:
                    result = ray.get(ref)
                except died as exc:
                    replace(f.slot)
                    why = f"worker died ({type(exc).__name__})"
                    if f.item.attempts < 2:
                        f.item.retried = why
                        pending.appendleft(f.item)
                        log.warning("%s: %s; running it again", _label(f.item), why)
                        continue
                    result = lost(f, f"{why} twice")
                except RayTaskError as exc:  # the worker raised past its own guard
                    idle.append(f.slot)
                    result = lost(f, f"{type(exc.cause).__name__ if exc.cause else 'error'}: {str(exc.cause or exc)[:300]}", "(error)")
                else:
                    idle.append(f.slot)
                result.update(attempts=f.item.attempts, retried=f.item.retried or None, dispatch_wall_s=round(time.perf_counter() - f.started, 4))
                finish(f.item, result)
            now = time.perf_counter()
            for ref, f in list(flights.items()):
                if now - f.started > self.timeout_s:
                    flights.pop(ref)
                    replace(f.slot)
                    result = lost(f, f"timed out after {self.timeout_s:g} s wall")
                    result.update(attempts=f.item.attempts, retried=f.item.retried or None, dispatch_wall_s=round(now - f.started, 4))
                    finish(f.item, result)


def _label(item: Item) -> str:
    return item.payload.id


def _engine_failure(item: Item, reason: str, node: str = "(engine)") -> dict[str, Any]:
    """The record of an item the engine, not the robot, lost."""
    if item.kind == "encode":
        return {"error": reason, "lost": True}
    return {**item.payload.public(), "outcome": "failure", "run_outcome": "lost", "criterion_met": False, "judged": "",
            "failing_node": node, "reason": reason, "run_reason": reason, "timing": {}}
