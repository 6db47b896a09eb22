"""The units of motion a task behaviour is made of, executed one control cycle at a time.

A task behaviour (``task_library/<task>/behaviour.py``) describes its motion as a Python
generator that yields steps — follow this timed joint trajectory; close the hand until the
fingers stall; move along the axis until the force reaches 5 N.  The generator runs inside
``update()``, so a step can be planned from the world *as it is when the previous one
ends* (the object's pose now, not the demonstration's), and ``update()`` never blocks: each
tick advances the current step by exactly one control period.

A step fails by raising :class:`lfo_bt.errors.TaskFailure` with the reason a user reads.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from lfo_bt.errors import TaskFailure

__all__ = ["Step", "StepContext", "Follow", "Hand", "Servo", "Wait"]


class StepContext(Protocol):
    """What a step needs from the decoder: the clock, the world, joint and hand commands."""

    dt: float

    def world(self) -> Any: ...

    def command_joints(self, q: Mapping[str, float]) -> None: ...

    def command_hand(self, side: str, closure: float) -> None: ...


class Step:
    """One motion unit: ``start`` once, then ``advance`` every control cycle until it
    returns True (done).  ``feedback`` is shown next to the node."""

    feedback: str = ""

    def start(self, ctx: StepContext) -> None:  # noqa: B027 - optional
        pass

    def advance(self, ctx: StepContext) -> bool:
        raise NotImplementedError


@dataclass
class Follow(Step):
    """Stream a timed joint trajectory (``trajectory.duration`` [s], ``joint_targets(t) -> {joint: q}``),
    then hold its last point for ``settle`` seconds; ``until(world)`` ends it early."""

    trajectory: Any
    settle: float = 0.1
    until: Callable[[Any], bool] | None = None
    feedback: str = ""
    t: float = field(default=0.0, init=False)

    def advance(self, ctx: StepContext) -> bool:
        self.t += ctx.dt
        tt = min(self.t, self.trajectory.duration)
        ctx.command_joints(self.trajectory.joint_targets(tt))
        if self.until is not None and self.until(ctx.world()):
            return True
        return self.t >= self.trajectory.duration + self.settle


@dataclass
class Hand(Step):
    """Drive a hand to ``closure`` (0 open … 1 closed) over ``duration`` [s]; done when
    ``until(world)`` holds after ``min_time``, or at ``duration`` (then ``require``
    decides whether a missing ``until`` is a failure)."""

    side: str
    closure: float
    duration: float = 0.8
    until: Callable[[Any], bool] | None = None
    min_time: float = 0.2
    require: str | None = None  #: failure reason if ``until`` never held
    start_closure: float = 0.0
    feedback: str = ""
    t: float = field(default=0.0, init=False)

    def advance(self, ctx: StepContext) -> bool:
        self.t += ctx.dt
        ramp = min(1.0, self.t / max(self.duration * 0.6, ctx.dt))
        ctx.command_hand(self.side, self.start_closure + (self.closure - self.start_closure) * ramp)
        if self.until is not None and self.t >= self.min_time and self.until(ctx.world()):
            return True
        if self.t >= self.duration:
            if self.require and self.until is not None:
                raise TaskFailure(self.require)
            return True
        return False


@dataclass
class Servo(Step):
    """A closed loop: every cycle ``control(world, t) -> {joint: q}`` sets the targets; done
    when ``until(world)`` holds; a failure with ``reason`` after ``timeout`` [s]."""

    control: Callable[[Any, float], Mapping[str, float] | None]
    until: Callable[[Any], bool]
    timeout: float
    reason: str
    feedback_fn: Callable[[Any], str] | None = None
    t: float = field(default=0.0, init=False)
    feedback: str = ""

    def advance(self, ctx: StepContext) -> bool:
        self.t += ctx.dt
        world = ctx.world()
        if self.feedback_fn is not None:
            self.feedback = self.feedback_fn(world)
        if self.until(world):
            return True
        if self.t > self.timeout:
            raise TaskFailure(self.reason)
        q = self.control(world, self.t)
        if q is not None:
            ctx.command_joints(q)
        return False


@dataclass
class Wait(Step):
    """Let physics run for ``duration`` [s] with the targets unchanged."""

    duration: float
    feedback: str = ""
    t: float = field(default=0.0, init=False)

    def advance(self, ctx: StepContext) -> bool:
        self.t += ctx.dt
        return self.t >= self.duration

