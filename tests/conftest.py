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
import fcntl
import json
import tempfile
import uuid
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
    if not hasattr(config, "workerinput") and getattr(config.option, "numprocesses", None) \
            and getattr(config.option, "testrunuid", "") is None:
        config.option.testrunuid = uuid.uuid4().hex  # the workers' run id, known here to clean up


#: Test files that share one OS resource and go to one worker: the DDS tests.
SERIAL_GROUPS = {"dds": ("test_dds_",)}
#: Tests that run *alone*: while one runs, the other workers wait between their tests.  The
#: DDS tests each run an emulated robot at 500 Hz beside the client, under a 50-ms watchdog;
#: with a MuJoCo test on the other core, 2 cores hold 3 busy processes and the robot starves.
EXCLUSIVE_FILES = ("test_dds_",)
#: The files that take longest (minutes: MediaPipe over the real clips, Ray start-ups, the
#: DDS emulator).  They are handed out first, so that two workers finish together rather than
#: one starting the video tests when the other is done.
LONGEST_FIRST = ("test_video.py", "test_eval.py", "test_dds_", "test_one_shot.py", "test_posture_articulation.py")


def _group(item) -> str:
    name = item.path.name
    for group, prefixes in SERIAL_GROUPS.items():
        if name.startswith(prefixes):
            return group
    return name


def pytest_collection_modifyitems(config, items) -> None:
    """With pytest-xdist (``-n``, the default in ``pyproject.toml``), whole files go to one
    worker (their module fixtures -- a perceived clip, a Ray evaluation -- are computed once),
    the DDS files share one worker, and the longest files are dealt first.  Without xdist the
    order is pytest's own."""
    if not getattr(config.option, "loadgroup", False):  # set on the workers of ``--dist loadgroup``
        return
    for item in items:
        item.add_marker(pytest.mark.xdist_group(_group(item)))

    def rank(item) -> int:
        name = item.path.name
        return next((i for i, p in enumerate(LONGEST_FIRST) if name.startswith(p)), len(LONGEST_FIRST))

    items.sort(key=rank)  # stable: pytest's order within a file and among the rest


def _lock_files(run_id: str | None = None) -> tuple[Path, Path] | None:
    """This xdist run's two lock files (in the temp folder, named by the run's id), or None
    when the tests run in one process."""
    run_id = run_id or os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if not run_id:
        return None
    base = Path(tempfile.gettempdir()) / f"lfo-bt-pytest-{run_id}"
    return base.with_suffix(".turnstile"), base.with_suffix(".lock")


def pytest_unconfigure(config) -> None:
    """The xdist controller removes the run's lock files once its workers are gone."""
    run_id = getattr(config.option, "testrunuid", None)
    if hasattr(config, "workerinput") or not run_id:
        return
    for f in _lock_files(run_id) or ():
        f.unlink(missing_ok=True)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """A readers-writer lock across the xdist workers, held over each test's whole protocol
    (setup, module fixtures included, call and teardown): every test takes it shared, an
    :data:`EXCLUSIVE_FILES` test takes it exclusive.  The turnstile gives a waiting exclusive
    test its turn, so a stream of shared tests on the other worker cannot starve it."""
    files = _lock_files()
    if files is None:
        yield
        return
    exclusive = item.path.name.startswith(EXCLUSIVE_FILES)
    with open(files[0], "a+") as turnstile, open(files[1], "a+") as lock:
        fcntl.flock(turnstile, fcntl.LOCK_EX)
        fcntl.flock(lock, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        fcntl.flock(turnstile, fcntl.LOCK_UN)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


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
