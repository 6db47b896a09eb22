"""The real-data tests read ../shared/data relative to the project, and cannot pass silently
without it: missing data skips with the path as the reason, or fails when the run requires it."""

from __future__ import annotations

import pytest

import conftest
from conftest import ROOT, SHARED_DATA, shared_data


def test_shared_data_is_relative_to_the_project():
    assert SHARED_DATA == ROOT.parent / "shared" / "data"
    assert "/work/shared" not in (ROOT / "tests" / "test_posture_cli.py").read_text()
    assert "/work/shared" not in (ROOT / "tests" / "test_recording.py").read_text()


def test_missing_data_skips_naming_the_path(tmp_path, monkeypatch):
    monkeypatch.setattr(conftest, "SHARED_DATA", tmp_path / "nowhere")
    monkeypatch.delenv(conftest.REQUIRE_DATA_ENV, raising=False)
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr(conftest, "_CONFIG", None)
    with pytest.raises(pytest.skip.Exception, match=r"real data missing: .*nowhere/clip\.csv"):
        shared_data("clip.csv")


@pytest.mark.parametrize("env", [{"CI": "true"}, {conftest.REQUIRE_DATA_ENV: "1"}])
def test_missing_data_fails_when_required(tmp_path, monkeypatch, env):
    monkeypatch.setattr(conftest, "SHARED_DATA", tmp_path / "nowhere")
    monkeypatch.delenv(conftest.REQUIRE_DATA_ENV, raising=False)
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr(conftest, "_CONFIG", None)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    with pytest.raises(pytest.fail.Exception, match=r"real data missing: .*nowhere/clip\.csv.*required"):
        shared_data("clip.csv")


def test_present_data_is_returned():
    p = shared_data("kinect-v2-gestures/Ges01_wavehand.csv")
    assert p.is_file() and p.is_relative_to(SHARED_DATA)
