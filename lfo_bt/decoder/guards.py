"""Conditions read from the real world state — never timers.

* :class:`Condition` — a leaf: SUCCESS if its check holds now, else FAILURE with the check's
  reason (preconditions before a grasp, postconditions after each task).
* :class:`HoldingGuard` — a decorator over an operation's tasks: after every tick of its
  child it asks the world whether the hand still holds the object, and fails the subtree if
  contact has been lost for longer than a short debounce (finger contacts flicker for a few
  milliseconds while sliding; a dropped cup stays dropped).
* :class:`ContactGuard` — the same watch over a non-prehensile operation, on a contact
  condition instead of the grip: a pushed object stays supported by a surface and upright.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Status

from lfo_bt.tasks import Check

__all__ = ["Condition", "HoldingGuard", "ContactGuard"]


class Condition(py_trees.behaviour.Behaviour):
    """Evaluate ``check() -> Check`` once per tick."""

    def __init__(self, name: str, check: Callable[[], Check], on_fail: Callable[[str, str], None] | None = None):
        super().__init__(name)
        self.check = check
        self.on_fail = on_fail

    def update(self) -> Status:
        verdict = self.check()
        self.feedback_message = verdict.reason
        if verdict.ok:
            return Status.SUCCESS
        if self.on_fail:
            self.on_fail(self.name, verdict.reason)
        return Status.FAILURE


class HoldingGuard(py_trees.decorators.Decorator):
    """Fail the decorated subtree when ``holding() -> Check`` stays false for ``debounce`` [s]."""

    def __init__(
        self,
        name: str,
        child: py_trees.behaviour.Behaviour,
        holding: Callable[[], Check],
        dt: float,
        debounce: float = 0.15,
        on_fail: Callable[[str, str], None] | None = None,
    ):
        super().__init__(name=name, child=child)
        self.holding = holding
        self.dt = dt
        self.debounce = debounce
        self.on_fail = on_fail
        self._lost = 0.0

    def initialise(self) -> None:
        self._lost = 0.0

    def update(self) -> Status:
        verdict = self.holding()
        self._lost = 0.0 if verdict.ok else self._lost + self.dt
        if self._lost > self.debounce:
            reason = f"{self.name}: lost — {verdict.reason}"
            self.feedback_message = reason
            if self.on_fail:
                self.on_fail(self.name, reason)
            return Status.FAILURE
        child = self.decorated.status
        self.feedback_message = "" if verdict.ok else f"contact lost for {self._lost:.2f}s"
        return child


class ContactGuard(HoldingGuard):
    """Fail the decorated subtree when ``contact() -> Check`` stays false for ``debounce`` [s]:
    the guard of a non-prehensile operation, whose object is never held (a push keeps it on
    its surface, standing)."""

    def __init__(
        self,
        name: str,
        child: py_trees.behaviour.Behaviour,
        contact: Callable[[], Check],
        dt: float,
        debounce: float = 0.15,
        on_fail: Callable[[str, str], None] | None = None,
    ):
        super().__init__(name, child, holding=contact, dt=dt, debounce=debounce, on_fail=on_fail)
