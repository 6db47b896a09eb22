"""Faults for the MuJoCo kitchen: what the decoder's guards must catch.

Used by tests and benchmarks to show that a failure ends in FAILURE with a reason, a safe
stop and no joint-limit violation.  Each fault is physical or a change of the scene made at
reset time, before the tree starts — never a pose write during a run:

* :func:`remove_object` — the object is not where the environment model says (someone took
  it away before the grasp): its free joint is placed off the furniture at reset.
* :class:`Knock` — an external push on an object for a few control periods: a force on the
  body, which then moves by physics.  A *bump* (someone brushes the cup mid-carry: 5 N for
  0.15 s, 0.75 N·s) is what a grasp must ride out; a *knock* (300 N sideways and 150 N up
  for 0.1 s) is what takes the cup out of the hand, and the holding guard must catch it.
* :func:`lock_articulation` — a latched door or drawer: its joint range shrinks to the
  closed stop.
* :func:`seize_articulation` — a stiff door or drawer: its joint's dry friction is raised
  (``frictionloss``, N·m for a hinge, N for a rail), so it moves only under a larger force.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

__all__ = ["remove_object", "lock_articulation", "seize_articulation", "Knock"]

#: Where a removed object is put: on the floor behind the robot [m, world].
AWAY = (-0.8, 0.8, 0.05)


def remove_object(backend: Any, name: str) -> None:
    """Reset-time scene edit: ``name`` is taken off the furniture (before the run starts)."""
    m, d = backend.model, backend.data
    body = backend.environment.object(name).body
    jid = int(m.body_jntadr[m.body(body).id])
    qa, va = int(m.jnt_qposadr[jid]), int(m.jnt_dofadr[jid])
    d.qpos[qa : qa + 3] = AWAY
    d.qvel[va : va + 6] = 0.0
    mujoco.mj_forward(m, d)


def lock_articulation(backend: Any, name: str) -> None:
    """Reset-time scene edit: the joint of ``name`` cannot leave its closed stop (a latch)."""
    m = backend.model
    art = backend.environment.articulation(name)
    j = m.joint(art.joint).id
    lo = float(m.jnt_range[j][0])
    m.jnt_range[j] = [lo, lo + 1e-3]


def seize_articulation(backend: Any, name: str, friction: float) -> None:
    """Reset-time scene edit: the joint of ``name`` gets dry friction ``friction`` [N·m for a
    hinge, N for a rail] (the kitchen's fridge hinge has 0.2 N·m, its drawer 0.5 N)."""
    m = backend.model
    art = backend.environment.articulation(name)
    m.dof_frictionloss[int(m.jnt_dofadr[m.joint(art.joint).id])] = float(friction)


@dataclass
class Knock:
    """Push ``name`` with ``force`` [N, world] for ``duration`` [s], once ``when(context)``
    first holds (e.g. the carry has started).  Pass as ``execute(..., on_cycle=knock)``."""

    name: str
    force: Sequence[float]
    when: Callable[[Any], bool]
    duration: float = 0.15
    started: float | None = field(default=None, init=False)
    cycles_on: int = field(default=0, init=False)  #: control periods the force was applied

    @property
    def impulse_Ns(self) -> float:
        """|force| × duration [N·s]."""
        return float(np.linalg.norm(self.force)) * self.duration

    def __call__(self, context: Any) -> None:
        backend = context.backend
        bid = backend.model.body(backend.environment.object(self.name).body).id
        t = context.time()
        if self.started is None and self.when(context):
            self.started = t
        on = self.started is not None and t - self.started < self.duration
        self.cycles_on += int(on)
        backend.data.xfrc_applied[bid, :3] = np.asarray(self.force, float) if on else 0.0
