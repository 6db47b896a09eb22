"""Shared fixtures: the repository's examples and a minimal valid task model."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU (Mesa); set before mujoco loads

import copy
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"
SHARED_DATA = ROOT.parent / "shared" / "data"

MINIMAL = {
    "schema_version": "1.0",
    "instruction": "Pick up a red cup and place it on the shelf.",
    "scene": "kitchen",
    "operations": [
        {
            "tasks": [
                {"type": "grasp", "skill": {"object": "cup", "attributes": {"color": "red"}, "hand": "left", "location": "table-top"}},
                {"type": "PC-NC", "skill": {"axis": [0, 0, 1], "force": 2.0}},
                {"type": "NC-NC", "skill": {"waypoints": [[0.27, 0.02, 0.93], [0.33, 0.32, 0.93]]}},
                {"type": "NC-PC", "skill": {"axis": [0, 0, -1], "force": 2.0}},
                {"type": "release", "skill": {"location": "shelf-top"}},
            ]
        }
    ],
}


@pytest.fixture
def minimal_doc() -> dict:
    return copy.deepcopy(MINIMAL)


@pytest.fixture
def write_json(tmp_path):
    def _write(data, name="t.json") -> Path:
        p = tmp_path / name
        p.write_text(data if isinstance(data, str) else json.dumps(data))
        return p

    return _write
