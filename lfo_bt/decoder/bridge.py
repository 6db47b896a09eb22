"""Lock-step bridge: blocking motion code runs one control period per tree tick.

The motion primitives (:mod:`lfo_bt.motion.primitives`) are written the way a robotics
engineer scripts a robot: plan, then stream ``set_joint_targets`` / ``step`` in a loop, with
guards.  A behaviour tree wants the opposite shape — ``update()`` returns after one cycle.
The bridge gives both: a task's script runs in a worker thread against a
:class:`SteppedBackend`, whose ``step()`` hands control back to the tree and waits for the
next tick.  The two threads never run at the same time (strict hand-off), so the script
sees exactly the world the tree's guards see, and the tree can interrupt it between any
two control periods — ``cancel()`` makes the script's next ``step()`` raise
:class:`Cancelled`, which unwinds it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["Cancelled", "SteppedBackend", "LockStep"]


class Cancelled(BaseException):
    """Raised inside a script whose behaviour was interrupted (not an error: BaseException,
    so a script's ``except Exception`` does not swallow it)."""


class LockStep:
    """Runs ``script()`` in a worker; :meth:`advance` lets it run until it wants one control
    period to pass (or finishes)."""

    def __init__(self, script: Callable[[], Any], name: str = "task"):
        self._script = script
        self.name = name  #: the behaviour (tree node) whose script this is
        self._go = threading.Semaphore(0)  # tree → worker: run
        self._yielded = threading.Semaphore(0)  # worker → tree: I want a step / I am done
        self._cancel = False
        self.done = False
        self.result: Any = None
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._main, name=f"lfo-bt {name}", daemon=True)
        self._started = False

    def _main(self) -> None:
        self._go.acquire()
        try:
            if self._cancel:
                raise Cancelled()
            self.result = self._script()
        except Cancelled:
            pass
        except BaseException as exc:  # handed to the tree's thread
            self.error = exc
        finally:
            self.done = True
            self._yielded.release()

    def wait_for_tick(self) -> None:
        """Called by the worker: give the tree this control period; resume on the next tick."""
        self._yielded.release()
        self._go.acquire()
        if self._cancel:
            raise Cancelled()

    def advance(self) -> bool:
        """Called by the tree: run the script until its next step request; True when done."""
        if self.done:
            return True
        if not self._started:
            self._started = True
            self._thread.start()
        self._go.release()
        self._yielded.acquire()
        return self.done

    def cancel(self) -> None:
        """Interrupt the script at its next step request and wait for it to unwind."""
        if self.done or not self._started:
            self.done = True
            return
        self._cancel = True
        self._go.release()
        self._yielded.acquire()
        self._thread.join(timeout=5.0)


class SteppedBackend:
    """A backend whose ``step`` / ``advance`` / ``wait`` pass control back to the tree.

    Everything else is delegated to the real backend.  Joint commands are reported to
    ``on_command`` so the decoder knows the commanded state a safe stop starts from.
    """

    def __init__(
        self,
        backend: Any,
        lockstep: Callable[[], LockStep | None],
        world: Callable[[], Any],
        on_command: Callable[[Mapping[str, float]], None],
        on_hand: Callable[[str, Any], None],
    ):
        self._backend = backend
        self._lockstep = lockstep
        self._world = world
        self._on_command = on_command
        self._on_hand = on_hand

    def __getattr__(self, name: str) -> Any:
        return getattr(self._backend, name)

    def world(self) -> Any:
        return self._world()

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        self._on_command(targets)

    def set_hand(self, side: str, closure: Any) -> None:
        self._on_hand(side, closure)

    def advance(self, n: int = 1) -> None:
        ls = self._lockstep()
        if ls is None:
            raise RuntimeError("a script stepped the robot outside a running behaviour")
        for _ in range(int(n)):
            ls.wait_for_tick()

    def step(self, n: int = 1) -> Any:
        self.advance(n)
        return self._world()

    def wait(self, seconds: float) -> Any:
        return self.step(max(1, int(round(seconds * self._backend.control_rate))))
