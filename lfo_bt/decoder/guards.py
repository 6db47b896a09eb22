"""Conditions read from the real world state — never timers.

* :class:`Condition` — a leaf: SUCCESS if its check holds now, else FAILURE with the check's
  reason (preconditions before a grasp, postconditions after each task).
* :class:`HoldingGuard` — a decorator over an operation's tasks: after every tick of its
  child it asks the world whether the hand still holds the object, and fails the subtree if
  contact has been lost for longer than a short debounce (finger contacts flicker for a few
  milliseconds while sliding; a dropped cup stays dropped).
* :class:`ContactGuard` — the same watch over a non-prehensile operation, on a contact
  condition instead of the grip: a pushed object stays supported by a surface and upright.
* :func:`opposition` — what "holding" means: the thumb presses the object against at least
  one opposing finger or the palm, each side with more than :data:`MIN_GRIP_N`.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Status

from lfo_bt.backend import HandContact
from lfo_bt.tasks import Check

__all__ = ["Condition", "HoldingGuard", "ContactGuard", "opposition", "MIN_GRIP_N"]

#: Least normal force [N] of the thumb on a held object, and of the opposing fingers and palm
#: together against it, for the hand to hold it.  Above the cup's weight (1.5 N), so a cup
#: lying in an open hand — leaning on the thumb, or not touching it at all — is not held; far
#: below what a closed Dex3 hand presses in MuJoCo (measured on the examples, seed 2: the
#: thumb 63 N against 93 N of fingers and palm on the cup, 33 N on the sponge, 27–44 N on the
#: fridge and drawer handles).
MIN_GRIP_N = 2.0


def opposition(hand: HandContact, body: str, what: str | None = None) -> Check:
    """Whether ``hand`` holds ``body``: the thumb presses it against a finger or the palm,
    each side above :data:`MIN_GRIP_N`.  The reason gives the squeeze
    (:meth:`HandContact.squeeze_N`: the smaller of the two opposing sides) — not the sum of
    every contact's force, which counts the same squeeze twice and the weight besides."""
    name = what or body
    thumb = hand.thumb_force_by_body.get(body, 0.0)
    fingers = hand.finger_force_by_body.get(body, 0.0)
    palm = hand.palm_force_by_body.get(body, 0.0)
    if thumb > MIN_GRIP_N and fingers + palm > MIN_GRIP_N:
        return Check(True, f"{name}: squeezed {hand.squeeze_N(body):.1f} N (thumb {thumb:.1f} N against fingers "
                           f"{fingers:.1f} N + palm {palm:.1f} N)")
    if body not in hand.bodies:
        return Check(False, f"{name} is not in the {hand.side} hand (touching {', '.join(sorted(hand.bodies)) or 'nothing'})")
    return Check(False, f"{name} is not held by the {hand.side} hand: thumb {thumb:.1f} N against fingers {fingers:.1f} N "
                        f"+ palm {palm:.1f} N (each side needs > {MIN_GRIP_N:g} N)")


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
