"""``lfo-bt schema``: print the JSON Schema of task-model documents (installed task types)."""

from __future__ import annotations

import argparse
import json

from lfo_bt.model.taskmodel import document_model


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("schema", help="print the task-model JSON Schema", description=__doc__)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    schema = document_model().model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "lfo-bt task model"
    print(json.dumps(schema, indent=2))
    return 0
