"""The task-model document: operations of chained tasks, each with its skill parameters.

A GMR operation is ``grasp, task…, release`` (Fig. 2c); a non-prehensile operation (tasks
whose plugin declares ``TaskSpec(prehensile=False)``, an open-hand push) has neither grasp
nor release.  Consecutive tasks must chain:
the end state of one is the start state of the next (PC-NC → NC-NC → NC-PC).  Which task
types exist — and which skill model each carries — is not known here: task plugins declare
it, and :func:`document_model` builds the concrete pydantic model (a discriminated union on
``type``) from the registry.  So a third-party task validates exactly like a built-in one,
and ``lfo-bt schema`` prints the schema of what is installed.

Other tools read ``operations[i].tasks[j].type``: keep these names.
"""

from __future__ import annotations

import functools
import json
import re
import os
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from lfo_bt.errors import TOP_LEVEL, BadInput
from lfo_bt.fileio import atomic_write, read_json
from lfo_bt.model.bounds import MAX_DEMONSTRATION_S, MAX_HAND_FORCE_N, Seconds
from lfo_bt.model.posture import PostureSequence
from lfo_bt.model.skills import SkillParameters
from lfo_bt.model.states import GRASP, RELEASE, ContactState

if TYPE_CHECKING:  # pragma: no cover
    from lfo_bt.plugins import Registry

__all__ = [
    "SCHEMA_VERSION",
    "Provenance",
    "Task",
    "Operation",
    "TaskModelDocument",
    "document_model",
    "validate_document",
    "load_task_model",
    "write_task_model",
    "format_loc",
]

SCHEMA_VERSION = "1.0"


class Provenance(BaseModel):
    """Where a task model came from, so a result can be traced to its demonstration."""

    model_config = ConfigDict(extra="forbid")

    source: str | None = Field(default=None, description="demonstration file, or 'hand-written'")
    encoder: str | None = Field(default=None, description="encoder name and version")
    created: str | None = Field(default=None, description="ISO 8601 time of encoding")
    notes: str | None = None


class Task(BaseModel):
    """One task model: a task type and its skill parameters, plus the demonstrated posture."""

    model_config = ConfigDict(extra="forbid")

    type: str = Field(description="'grasp', 'release' or a transition such as 'PC-NC'")
    skill: SkillParameters
    posture: PostureSequence | None = Field(default=None, description="per-frame arm posture (Sec. III-B)")
    t_start: Seconds | None = Field(default=None, description=f"segment start in the demonstration [s], 0..{MAX_DEMONSTRATION_S:g}")
    t_end: Seconds | None = Field(default=None, description=f"segment end in the demonstration [s], 0..{MAX_DEMONSTRATION_S:g}")

    @model_validator(mode="after")
    def _ordered_times(self) -> Task:
        if self.t_start is not None and self.t_end is not None and self.t_start > self.t_end:
            raise ValueError(f"t_start {self.t_start:g} s is after t_end {self.t_end:g} s")
        return self


class Operation(BaseModel):
    """A GMR operation: grasp, tasks…, release."""

    model_config = ConfigDict(extra="forbid")

    name: str | None = Field(default=None, description="human-readable label, e.g. 'pick-carry-place cup'")
    tasks: list[Task]


class TaskModelDocument(BaseModel):
    """A task-model file: what was said, where it came from, and the operations in order."""

    model_config = ConfigDict(extra="forbid")

    schema_version: Literal["1.0"] = SCHEMA_VERSION
    instruction: str = Field(description="the demonstrator's verbal instruction")
    scene: str | None = Field(default=None, description="environment model the areas refer to, e.g. 'kitchen'")
    provenance: Provenance = Field(default_factory=Provenance)
    operations: list[Operation] = Field(min_length=1)


@functools.lru_cache(maxsize=8)
def _document_model_for(types: tuple[tuple[str, type[SkillParameters]], ...]) -> type[TaskModelDocument]:
    task_models = [
        create_model(f"Task[{t}]", __base__=Task, type=(Literal[t], ...), skill=(model, ...))  # type: ignore[call-overload]
        for t, model in types
    ]
    union: Any = Annotated[Union[tuple(task_models)], Field(discriminator="type")]  # noqa: UP007
    op = create_model("Operation", __base__=Operation, tasks=(list[union], Field(min_length=1)))
    return create_model("TaskModelDocument", __base__=TaskModelDocument, operations=(list[op], Field(min_length=1)))


def document_model(registry: Registry | None = None) -> type[TaskModelDocument]:
    """The concrete document model for the task types the registry knows."""
    if registry is None:
        from lfo_bt.plugins import get_registry

        registry = get_registry()
    return _document_model_for(tuple(sorted((t, s.skill_model) for t, s in registry.tasks.items())))


_NAME = re.compile(r"[A-Za-z_][\w-]*")


def format_loc(loc: tuple[Any, ...], tags: set[str] = frozenset()) -> str:  # type: ignore[assignment]
    """``('operations', 0, 'tasks', 2, 'PC-NC', 'skill', 'axis')`` → ``operations[0].tasks[2].skill.axis``.

    The discriminator tag pydantic inserts after a task index is dropped: users never wrote it.
    A key that is not a plain name (``""``, ``"a b"``, ``"[/]"``) is written ``["a b"]``, quoted
    as JSON, so every path stays readable and unambiguous.
    """
    out = ""
    prev: Any = None
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif isinstance(prev, int) and part in tags:
            pass
        elif _NAME.fullmatch(str(part)):
            out += ("." if out else "") + str(part)
        else:
            out += f"[{json.dumps(str(part))}]"
        prev = part
    return out or TOP_LEVEL


#: Why a bound holds, said after the number that broke it (keyed by the field's name).
_BOUND_WHY = {
    "force": f"the G1's hand exerts at most {MAX_HAND_FORCE_N:g} N",
    "waypoints": "a point of a household scene",
    "origin": "a point of a household scene",
    "center": "a point of a household scene",
    "t_start": "a time in a demonstration",
    "t_end": "a time in a demonstration",
    "t": "a time in a demonstration",
}
_BOUND_ERRORS = {"less_than_equal", "greater_than_equal", "less_than", "greater_than", "too_long", "too_short"}


def _json_type(x: Any) -> str:
    """The JSON name of a parsed value's type, for 'must be a number, not a string'."""
    if isinstance(x, bool):
        return "a boolean"
    return {str: "a string", list: "an array", dict: "an object", type(None): "null", int: "an integer"}.get(
        type(x), type(x).__name__)


def _short(x: Any, n: int = 40) -> str:
    r = repr(x)
    return r if len(r) <= n else r[: n - 1] + "…"


def _pydantic_problems(exc: ValidationError, tags: set[str]) -> list[tuple[str, str]]:
    problems = []
    for e in exc.errors():
        loc = tuple(e["loc"])
        path = format_loc(loc, tags)
        msg = str(e["msg"]).removeprefix("Value error, ")
        kind = e["type"]
        value = e.get("input")
        if kind == "union_tag_invalid":
            path += ".type"
            msg = f"unknown task type {e['ctx'].get('tag')!r}; known: {', '.join(sorted(tags))}"
        elif kind == "union_tag_not_found":
            path += ".type"
            msg = "missing task type"
        elif kind == "literal_error" and path == "schema_version":
            msg = f"unsupported schema_version {value!r}; this lfo-bt reads {SCHEMA_VERSION!r}"
        elif kind == "finite_number":
            msg = f"not a finite number ({_short(value)}; an integer of more digits than a float holds reads as inf)"
        elif kind in ("float_type", "int_type"):
            msg = f"must be a JSON number, not {_json_type(value)} ({_short(value)})"
        elif kind in _BOUND_ERRORS:
            field = next((p for p in reversed(loc) if isinstance(p, str)), "")
            msg = msg.replace("Input should", "must").replace("List should", "must")
            shown = f"{len(value)} items" if isinstance(value, (list, tuple)) else _short(value)
            why = _BOUND_WHY.get(field)
            msg = f"{msg} (got {shown}{'; ' + why if why else ''})"
        problems.append((path, msg))
    return problems


def chain_problems(doc: TaskModelDocument, registry: Registry) -> list[tuple[str, str]]:
    """Contact-state chaining of every operation (Fig. 2c), as ``(json_path, message)``."""
    problems: list[tuple[str, str]] = []
    for i, op in enumerate(doc.operations):
        where = f"operations[{i}].tasks"
        types = [t.type for t in op.tasks]
        free = [j for j, t in enumerate(types) if t not in (GRASP, RELEASE) and not registry.tasks[t].prehensile]
        if free:
            problems += _non_prehensile_problems(where, types, free, registry)
            continue
        if types[0] != GRASP:
            problems.append((f"{where}[0].type", f"an operation starts with 'grasp', not {types[0]!r}"))
        if types[-1] != RELEASE:
            problems.append((where, f"the operation does not end with 'release' (its last task is {types[-1]!r})"))
        middle = list(enumerate(types))[1:-1]
        if not middle:
            problems.append((where, "no task between 'grasp' and 'release'"))
        prev_end: ContactState | None = None
        prev_type = ""
        for j, t in middle:
            if t in (GRASP, RELEASE):
                problems.append((f"{where}[{j}].type", f"{t!r} inside an operation: start a new operation instead"))
                prev_end = None
                continue
            spec = registry.tasks[t]
            if prev_end is None and j == 1 and spec.start == ContactState.NC:
                problems.append(
                    (f"{where}[{j}].type", f"{t} starts in NC, but a grasped object rests in contact; it cannot start free")
                )
            if prev_end is not None and spec.start != prev_end:
                problems.append(
                    (f"{where}[{j}].type", f"{t} starts in {spec.start.value}, but the previous task {prev_type} ends in {prev_end.value}")
                )
            prev_end, prev_type = spec.end, t
    return problems


def _non_prehensile_problems(where: str, types: list[str], free: list[int], registry: Registry) -> list[tuple[str, str]]:
    """An operation holding a non-prehensile task: every task of it needs no grasp (no grasp,
    no release, no task that needs a held object), and its tasks chain."""
    problems: list[tuple[str, str]] = []
    first = types[free[0]]
    for j, t in enumerate(types):
        if t in (GRASP, RELEASE):
            problems.append((f"{where}[{j}].type", f"{t!r} in an operation of {first!r}, which needs no grasp: "
                                                   f"a non-prehensile operation has no grasp and no release"))
        elif registry.tasks[t].prehensile:
            problems.append((f"{where}[{j}].type", f"{t} needs a held object and {first} needs no grasp: "
                                                   "put them in separate operations"))
    for j in range(1, len(types)):
        a, b = registry.tasks.get(types[j - 1]), registry.tasks.get(types[j])
        if j - 1 in free and j in free and a is not None and b is not None and a.end != b.start:
            problems.append((f"{where}[{j}].type", f"{types[j]} starts in {getattr(b.start, 'value', b.start)}, but the previous "
                                                   f"task {types[j - 1]} ends in {getattr(a.end, 'value', a.end)}"))
    return problems


def validate_document(data: Any, source: str = "<document>", registry: Registry | None = None) -> TaskModelDocument:
    """Validate a parsed JSON value as a task-model document; raise ``BadInput`` listing every
    problem with its JSON path."""
    if registry is None:
        from lfo_bt.plugins import get_registry

        registry = get_registry()
    if not isinstance(data, dict):
        raise BadInput(source, [(TOP_LEVEL, f"a task model is a JSON object, not {_json_type(data)}")])
    model = document_model(registry)
    tags = set(registry.tasks)
    try:
        doc = model.model_validate(data)
    except ValidationError as exc:
        raise BadInput(source, _pydantic_problems(exc, tags)) from None
    problems = chain_problems(doc, registry)
    if problems:
        raise BadInput(source, problems)
    return doc


def load_task_model(path: str | os.PathLike[str], registry: Registry | None = None) -> TaskModelDocument:
    """Read and validate a task-model JSON file."""
    p = str(path)
    return validate_document(read_json(p), p, registry)


def dump_document(doc: TaskModelDocument) -> str:
    """The document as pretty JSON text (what ``write_task_model`` writes)."""
    return json.dumps(doc.model_dump(mode="json", exclude_none=True), indent=2, allow_nan=False) + "\n"


def write_task_model(doc: TaskModelDocument, path: str | os.PathLike[str]) -> None:
    """Write atomically: a reader never sees half a file, and a failure leaves none."""
    atomic_write(path, dump_document(doc))
