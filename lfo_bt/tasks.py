"""What a task plugin is: a declaration (:class:`TaskSpec`) plus four behaviours.

A task plugin is one task type.  It declares its name, contact states, skill model and the
verbs it answers to, and provides

* an **encoder daemon** (``encode``) filling its skill parameters from a demonstration
  segment, and ``fit`` scoring how well a segment matches it;
* a **decoder behaviour** (``behaviour``) — a ``py_trees`` behaviour executing it;
* a **postcondition** (``postcondition``) — is the world in the task's end state?

:class:`TaskPlugin` turns those methods into the pluggy hooks, dispatching on the type, so
a plugin module is just ``plugin = MyTask()`` behind an entry point.  The built-in plugins
keep the daemon in ``<package>/daemon.py`` and the behaviour and postcondition in
``<package>/behaviour.py``; the default methods import them lazily, so loading the registry
(``lfo-bt plugins``, ``validate``) stays fast and a missing half says what is missing.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from lfo_bt import hookimpl
from lfo_bt.model.states import ContactState

__all__ = ["TaskSpec", "Check", "TaskPlugin", "TRANSITION_TRAVEL_M", "TARGET_KINDS"]

#: A contact transition (PC-NC, NC-PC, OP-PR, PR-OP, OR-RV, RV-OR) spans this much hand travel
#: [m]: the encoder cuts it from the neighbouring trajectory that long, and the decoder
#: executes it that long.  Table I gives these tasks no position parameter, so the two
#: sides share the convention here.
TRANSITION_TRAVEL_M = 0.05

#: The kinds of target a task may declare it acts on (``TaskSpec.applies_to``).
TARGET_KINDS = ("free", "revolute", "prismatic")


@dataclass(frozen=True)
class TaskSpec:
    """The declaration of one task type.

    ``verbs`` maps each verb lemma the task answers to onto its candidate task sequences
    (Table III), e.g. ``{"pick": (("PC-NC", "NC-NC"),)}``; a verb is owned by the task that
    opens its sequence.
    """

    type: str
    start: ContactState | None
    end: ContactState | None
    skill_model: type[BaseModel]
    verbs: dict[str, tuple[tuple[str, ...], ...]] = field(default_factory=dict)
    control: str = "position"  #: position | force | hybrid | grasp (Sec. III-C)
    summary: str = ""
    #: ``False``: the task needs no grasp (an open-hand push).  An operation of such tasks has
    #: no grasp and no release; its skill model then names ``object``, ``hand`` and
    #: ``location`` itself (the precondition reads them), and the tree guards it with a
    #: contact condition (the object stays supported and upright) instead of the holding guard.
    prehensile: bool = True
    #: What the task can act on — any of :data:`TARGET_KINDS` (``free``: a free object;
    #: ``revolute``/``prismatic``: an articulation of that kind).  Empty: anything.  The task
    #: detector drops a verb's candidate sequence whose tasks cannot act on the target the
    #: instruction names, so "push the drawer" and "push the cup" need not compete.
    applies_to: tuple[str, ...] = ()

    def applies(self, target_kind: str | None) -> bool:
        """Whether this task can act on a target of ``target_kind`` (unknown: yes)."""
        return target_kind is None or not self.applies_to or target_kind in self.applies_to


@dataclass(frozen=True)
class Check:
    """A postcondition's verdict, with the reason a user reads when it fails."""

    ok: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


class TaskPlugin:
    """Base class of task plugins; subclasses set :attr:`spec`."""

    spec: TaskSpec

    # -- the contract -----------------------------------------------------------------------
    def encode(self, segment: Any, context: Any) -> BaseModel:
        """Fill this task's skill parameters from a demonstration segment."""
        return self._part("daemon").encode(segment, context)

    def fit(self, segment: Any, context: Any) -> float:
        """How well ``segment`` fits this task (higher is better)."""
        return float(self._part("daemon").fit(segment, context))

    def behaviour(self, task: Any, context: Any) -> Any:
        """A ``py_trees`` behaviour executing ``task``."""
        return self._part("behaviour").behaviour(task, context)

    def postcondition(self, task: Any, world: Any, context: Any, outcome: Any = None) -> Check:
        """Whether ``world`` is in the end state of ``task``; ``outcome`` is what its
        behaviour measured or aimed at (``None`` if it did not run)."""
        return self._part("behaviour").postcondition(task, world, context, outcome)

    def implemented(self) -> dict[str, bool]:
        """Which halves of the contract this plugin has (shown by ``lfo-bt plugins``)."""
        out = {}
        for part in ("daemon", "behaviour"):
            try:
                self._part(part)
                out[part] = True
            except NotImplementedError:
                out[part] = False
        return out

    def _part(self, name: str) -> Any:
        package = type(self).__module__
        try:
            return importlib.import_module(f"{package}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{package}.{name}":
                raise
            raise NotImplementedError(f"{self.spec.type}: the plugin has no {name} (no module {package}.{name})") from None

    # -- pluggy hooks: dispatch on the task type ------------------------------------------------
    @hookimpl
    def lfo_bt_register_tasks(self, register: Any) -> None:
        register(self.spec)

    @hookimpl
    def lfo_bt_encode_skill(self, task_type: str, segment: Any, context: Any) -> Any:
        return self.encode(segment, context) if task_type == self.spec.type else None

    @hookimpl
    def lfo_bt_fit_score(self, task_type: str, segment: Any, context: Any) -> float | None:
        return self.fit(segment, context) if task_type == self.spec.type else None

    @hookimpl
    def lfo_bt_decoder_behaviour(self, task: Any, context: Any) -> Any:
        return self.behaviour(task, context) if task.type == self.spec.type else None

    @hookimpl
    def lfo_bt_postcondition(self, task: Any, world: Any, context: Any, outcome: Any) -> Check | None:
        return self.postcondition(task, world, context, outcome) if task.type == self.spec.type else None
