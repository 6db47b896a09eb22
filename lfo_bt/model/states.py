"""Contact states and the task set (paper Sec. III-A, Fig. 2).

A *state* is the contact state between the target object and its environment; a *task*
is a transition between two states.  ``grasp`` and ``release`` are tasks too: they change
the contact between the robot's hand and the object, not between object and environment.
"""

from __future__ import annotations

import enum

__all__ = ["ContactState", "TRANSITIONS", "GRASP", "RELEASE", "TASK_TYPES", "transition_states"]


class ContactState(str, enum.Enum):
    """The six contact states of Fig. 2a."""

    NC = "NC"  #: non-contact: the object is free in the air (held)
    PC = "PC"  #: planar contact: it rests on / slides along a surface
    PR = "PR"  #: prismatic contact: it slides along a rail (a drawer)
    OP = "OP"  #: one-way prismatic: at the end stop of a rail (drawer closed)
    RV = "RV"  #: revolute contact: it turns about a hinge (a door)
    OR = "OR"  #: one-way revolute: at the end stop of a hinge (door closed)


#: The ten transitions of Fig. 2b, as ``START-END``.
TRANSITIONS: tuple[str, ...] = (
    "NC-NC", "NC-PC", "PC-NC", "PC-PC",
    "OP-PR", "PR-OP", "PR-PR",
    "OR-RV", "RV-OR", "RV-RV",
)
GRASP = "grasp"
RELEASE = "release"
#: All twelve built-in task types.
TASK_TYPES: tuple[str, ...] = (GRASP, *TRANSITIONS, RELEASE)


def transition_states(task_type: str) -> tuple[ContactState, ContactState]:
    """``"PC-NC"`` → ``(PC, NC)``.  Raises ``ValueError`` for anything else."""
    start, sep, end = task_type.partition("-")
    if not sep:
        raise ValueError(f"{task_type!r} is not a transition START-END")
    return ContactState(start), ContactState(end)
