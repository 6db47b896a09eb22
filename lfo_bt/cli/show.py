"""``lfo-bt show FILE``: a task model's operations and tasks as a tree, with their key
skill parameters (rounded, with units) and a summary of the demonstrated postures."""

from __future__ import annotations

import argparse
from collections import Counter

from rich.console import Console
from rich.text import Text
from rich.tree import Tree

from lfo_bt.model.display import describe
from lfo_bt.model.taskmodel import Task, load_task_model


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help="print a task model as a tree", description=__doc__)
    p.add_argument("file", metavar="FILE")
    p.set_defaults(func=run)


def skill_lines(task: Task) -> list[str]:
    """The displayed skill parameters of a task, one ``name = value unit`` each, as its skill
    model declares them (:mod:`lfo_bt.model.display`)."""
    return [f"{name} = {value}" for name, value in describe(task.skill)]


def _posture_summary(task: Task) -> str | None:
    if not task.posture or not task.posture.frames:
        return None
    frames = task.posture.frames
    seg = "right_upper_arm"
    common = Counter(getattr(f, seg).value for f in frames).most_common(1)[0][0]
    fore = Counter(f.right_forearm.value for f in frames).most_common(1)[0][0]
    return f"posture: {len(frames)} frames, mostly {common} / {fore} (right upper arm / forearm)"


def run(args: argparse.Namespace) -> int:
    # Every label is a rich Text, never markup: a user's "[/]" or "[bold]" prints as written.
    doc = load_task_model(args.file)
    root = Tree(Text.assemble((str(args.file), "bold"), f"  “{doc.instruction}”  scene={doc.scene or '-'}"))
    for i, op in enumerate(doc.operations):
        branch = root.add(Text(f"operation {i}: {op.name or ''}".rstrip(": ")))
        for j, task in enumerate(op.tasks):
            times = f" [{task.t_start:.2f}–{task.t_end:.2f} s]" if task.t_start is not None and task.t_end is not None else ""
            node = branch.add(Text.assemble((task.type, "bold"), times))
            for line in skill_lines(task):
                node.add(Text(line))
            posture = _posture_summary(task)
            if posture:
                node.add(Text(posture))
    Console(soft_wrap=True, width=200, highlight=False, emoji=False).print(root)
    return 0
