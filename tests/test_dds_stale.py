"""Killing the G1 emulator mid-carry: the run ends in FAILURE ("robot state stale: … ms"),
exit 1, and the stop is the last command that leaves — checked by a spy on the topic."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import threading
import time

import pytest

from conftest import EXAMPLES
from dds_support import CLIENT_PRIORITY, ROOT, client_second, emulator  # noqa: F401  (the fixture)

pytestmark = pytest.mark.sim
pytest.importorskip("cyclonedds")

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from plugins.g1_dds.idl import TOPIC_ARM_SDK, LowCmd_  # noqa: E402
from plugins.g1_dds.idl_api import TOPIC_LOCO_REQUEST, Request_  # noqa: E402
from plugins.g1_dds.transport import DdsLink  # noqa: E402


def test_emulator_killed_mid_carry_is_a_stale_state_failure_with_nothing_sent_after(tmp_path, emulator):  # noqa: F811
    link = DdsLink("lo", emulator.domain, realtime_priority=CLIENT_PRIORITY)
    spy = link.reader(TOPIC_ARM_SDK, LowCmd_)
    loco_spy = link.reader(TOPIC_LOCO_REQUEST, Request_, qos=Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepAll))
    report = tmp_path / "report.json"
    run = subprocess.Popen(
        [sys.executable, "-m", "lfo_bt", "run", str(EXAMPLES / "pick-carry-place-cup.json"), "--report", str(report),
         "--backend", "g1-dds", "--network", "lo", "--domain", str(emulator.domain), "--display", "lines",
         "--backend-option", f"realtime_priority={CLIENT_PRIORITY}"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT, preexec_fn=client_second,
    )
    out: list[str] = []
    carrying = threading.Event()

    def read() -> None:
        for line in run.stdout:
            out.append(line)
            if "NC-NC INVALID -> RUNNING" in line:
                carrying.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert carrying.wait(120), "".join(out)[-2000:]
        time.sleep(1.0)  # well into the carry
        emulator.kill(signal.SIGKILL)
        killed = time.monotonic()
        assert run.wait(timeout=60) == 1, "".join(out)[-2000:]
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    reader.join(timeout=5)
    r = json.loads(report.read_text())
    assert r["outcome"] == "failure"
    m = re.fullmatch(r"robot state stale: (\d+\.\d) ms since the last rt/lowstate \(watchdog 50 ms\)", r["reason"])
    # the watchdog calls a state stale once its age is over 50 ms; the reason rounds it to 0.1 ms,
    # so an age of 50.04 ms reads "50.0" (a clean-clone CI run, 2026-12-17)
    assert m and 50 <= float(m.group(1)) < 500, r["reason"]
    names = {n["name"]: n for n in r["nodes"]}
    assert names["NC-NC"]["status"] == "FAILURE"
    assert "FAILURE: robot state stale" in "".join(out)
    # the stop is the last command on the topic: nothing after it
    seqs = [int(c.reserve[0]) for c in spy.take(64) if isinstance(c, LowCmd_)]
    assert seqs and max(seqs) == r["backend"]["stop"]["last_command_seq"]
    # walking (the default mobile mount): the last velocity request is the stop, zero, and
    # none came after it (the spy may miss the first few, sent while it was being discovered)
    reqs = [m for m in loco_spy.take(100_000) if isinstance(m, Request_)]
    sent = r["backend"]["locomotion"]["requests_sent"]
    assert reqs and json.loads(reqs[-1].parameter)["velocity"] == [0.0, 0.0, 0.0]
    ids = [m.header.identity.id for m in reqs]
    assert ids == sorted(ids) and sent - 5 <= len(reqs) <= sent
    assert time.monotonic() - killed < 30
