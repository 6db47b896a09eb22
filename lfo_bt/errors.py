"""One exception root, so callers (and the CLI) can tell our errors from bugs.

``BadInput`` is what the CLI turns into exit code 2: it always names the file and, where
there is one, the JSON path of each problem.
"""

from __future__ import annotations

__all__ = ["LfoError", "BadInput", "UnknownPlugin", "TaskFailure", "PlanningError", "TOP_LEVEL"]

#: The place a message names when the problem is the whole document (a JSON ``null`` where a
#: task model or a recording should be).
TOP_LEVEL = "(top level)"


class LfoError(Exception):
    """Root of every error lfo-bt raises on purpose."""


class BadInput(LfoError):
    """A file, argument or document the user gave is wrong.

    ``problems`` holds ``(json_path, message)`` pairs; ``str()`` renders one line each,
    prefixed with the file, e.g. ``t.json: operations[0].tasks[2].skill.axis: not a unit vector``.
    """

    def __init__(self, source: str, problems: list[tuple[str, str]] | str):
        if isinstance(problems, str):
            problems = [("", problems)]
        self.source = source
        self.problems = problems
        super().__init__(self.render())

    def render(self) -> str:
        lines = []
        for path, msg in self.problems:
            where = f"{self.source}: {path}: " if path else f"{self.source}: "
            lines.append(where + msg)
        return "\n".join(lines)


class UnknownPlugin(BadInput):
    """A task type, backend, scene or recording format that no plugin provides."""

    def __init__(self, kind: str, name: str, known: list[str], source: str = "lfo-bt"):
        self.kind, self.name, self.known = kind, name, known
        super().__init__(source, f"unknown {kind} {name!r}; known: {', '.join(sorted(known)) or 'none'}")


class TaskFailure(LfoError):
    """The robot could not achieve a task (a guard failed, a target out of reach...)."""


class PlanningError(TaskFailure):
    """IK or time parameterization found no feasible motion."""
