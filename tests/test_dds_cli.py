"""The hardware flags and verbs refuse bad input with exit 2 and a clear message, and a
missing robot is exit 1 — in process, no emulator."""

from __future__ import annotations

import pytest

from conftest import EXAMPLES
from dds_support import fresh_domain
from lfo_bt.cli import main

pytest.importorskip("cyclonedds")

CUP = str(EXAMPLES / "pick-carry-place-cup.json")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", CUP, "--network", "lo"], "backend 'mujoco' does not take network"),
        (["run", CUP, "--backend", "g1-dds", "--network", "nosuch0"], "--network: no network interface 'nosuch0'"),
        (["run", CUP, "--backend", "g1-dds", "--domain", "999"], "--domain: 999 is outside 0..232"),
        (["run", CUP, "--backend", "g1-dds", "--backend-option", "watchdog"], "--backend-option: 'watchdog' is not KEY=VALUE"),
        (["run", CUP, "--backend", "g1-dds", "--backend-option", "warp=9"], "unexpected keyword argument 'warp'"),
        (["run", CUP, "--backend", "g1-dds", "--seed", "3"], "give the seed to `lfo-bt emulate`"),
        (["emulate", "g1", "--network", "nosuch0"], "--network: no network interface 'nosuch0'"),
        (["estop", "--domain", "300"], "--domain: 300 is outside 0..232"),
        (["estop", "--backend", "warp-drive"], "unknown e-stop backend 'warp-drive'"),
    ],
)
def test_bad_hardware_input_is_exit_2(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_no_robot_on_the_domain_is_exit_1_with_the_reason(capsys):
    domain = fresh_domain()
    code = main(["run", CUP, "--backend", "g1-dds", "--network", "lo", "--domain", str(domain), "--backend-option", "connect_timeout_s=0.5"])
    assert code == 1
    err = capsys.readouterr().err
    assert "no environment model on rt/lfo_bt/environment" in err and f"lfo-bt emulate g1 --domain {domain}" in err
