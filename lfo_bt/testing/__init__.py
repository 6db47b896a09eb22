"""Testing task plugins without a simulator: a kinematic fake backend with scripted contacts
(:mod:`lfo_bt.testing.fake_backend`) and tick-by-tick test doubles (:mod:`lfo_bt.testing.doubles`).

The scripted kitchen programs (:mod:`lfo_bt.testing.scripted`) live here too; import them
from their module.  See ``docs/testing-plugins.md``.
"""

from lfo_bt.testing.doubles import (
    TaskRun,
    TickLog,
    behaviour_for,
    example_tasks,
    fake_context,
    make_task,
    postcondition_for,
    registry_with,
    run_task,
    run_tasks,
    tick,
)
from lfo_bt.testing.fake_backend import FakeBackend, Surface

__all__ = [
    "FakeBackend",
    "Surface",
    "TickLog",
    "tick",
    "fake_context",
    "make_task",
    "example_tasks",
    "behaviour_for",
    "postcondition_for",
    "registry_with",
    "TaskRun",
    "run_task",
    "run_tasks",
]
