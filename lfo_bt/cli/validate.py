"""``lfo-bt validate FILE…``: check task-model files; every problem with its JSON path.

Beyond the schema (strict numbers, physical bounds, contact-state chaining), a model that
names a built-in scene has its world points checked against that scene's extent."""

from __future__ import annotations

import argparse
import sys

from lfo_bt.errors import BadInput
from lfo_bt.scene import load_environment, scene_names
from lfo_bt.model.scene_bounds import point_problems
from lfo_bt.model.taskmodel import load_task_model


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check task-model files", description=__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="task-model JSON files")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    bad = 0
    for f in args.files:
        try:
            doc = load_task_model(f)
            if doc.scene in scene_names():
                problems = point_problems(doc, load_environment(doc.scene))
                if problems:
                    raise BadInput(f, problems)
        except BadInput as exc:
            bad += 1
            print(f"error: {exc}", file=sys.stderr)
            continue
        n_tasks = sum(len(op.tasks) for op in doc.operations)
        print(f"ok {f}: {len(doc.operations)} operation(s), {n_tasks} tasks")
    return 2 if bad else 0
