"""Shared fixtures: the repository's examples, a minimal valid task model, and the real data.

Real data (``../shared/data`` beside the checkout, see its README) is read only through
:func:`shared_data`.  Where it is missing a test **skips with the missing path as its reason**
(``pytest -rs`` lists them), and **fails** instead when the run asks for the data:
``pytest --require-data``, or the environment variable ``LFO_BT_REQUIRE_DATA=1``, or ``CI``
set to anything but ``""``/``0``/``false`` (every common CI service sets ``CI=true``).  So a
contributor's clone without the data still runs the rest, and CI cannot pass silently
without it.
"""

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
#: Environment variable that turns a missing-data skip into a failure.
REQUIRE_DATA_ENV = "LFO_BT_REQUIRE_DATA"


def pytest_addoption(parser) -> None:
    parser.addoption("--require-data", action="store_true", default=False,
                     help="fail (not skip) tests whose real data under ../shared/data is missing")


def _truthy(value: str | None) -> bool:
    return (value or "").strip().lower() not in ("", "0", "false", "no")


def data_required(config=None) -> bool:
    """Whether a missing real-data file is a failure in this run (see the module doc)."""
    opt = bool(config.getoption("--require-data")) if config is not None else False
    return opt or _truthy(os.environ.get(REQUIRE_DATA_ENV)) or _truthy(os.environ.get("CI"))


_CONFIG = None


def pytest_configure(config) -> None:
    global _CONFIG
    _CONFIG = config


def shared_data(relative: str) -> Path:
    """``../shared/data/<relative>``; skip (or fail, when required) with the path if missing."""
    p = SHARED_DATA / relative
    if p.exists():
        return p
    msg = (f"real data missing: {p} (lfo-bt reads ../shared/data beside the checkout; "
           f"see {SHARED_DATA / 'README.md'})")
    if data_required(_CONFIG):
        pytest.fail(msg + f" -- required by --require-data / {REQUIRE_DATA_ENV} / CI", pytrace=False)
    pytest.skip(msg)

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
