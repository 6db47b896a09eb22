"""The DDS link to the G1 emulator on loopback: round trip, control rate, packets lost.

Starts ``lfo-bt emulate g1`` (its own process, its own DDS domain), then runs a client
control loop at ``--rate`` Hz for ``--seconds``: each period one ``LowCmd_`` on
``rt/arm_sdk`` (CRC set, holding the start pose, a sequence number in ``reserve[0]``), while
a receiver thread blocked on a DDS waitset timestamps every ``LowState_`` (which echoes the
sequence number of the last command the emulator applied).

Figures:

* ``rtt_ms`` p50/p99/max — command written → first state that reflects it (echoes its
  sequence number or a later one).  Includes the emulator's wait for its next 2 ms physics
  step (on average half a period): it is the delay a controller sees.
* ``cmd_to_applied_ms`` p50/p99 — written → applied by the emulator (its ``reserve[3]``).
* ``state_latency_ms`` p50/p99 — a state's source time → received here (one machine, one clock).
* ``control_rate_hz`` achieved, and the p99 of the loop period [ms];
* ``state_rate_hz`` received;
* ``states_lost`` (gaps in the state tick), ``commands_lost`` (sent − applied by the emulator).

As root, both sides run real-time round-robin (``--priority``, as the tests do); otherwise
normal scheduling.  Usage: ``python benchmarks/bench_dds.py [--seconds 10] [--rate 500]
[--json]``.  Targets: rtt p99 ≤ 2 ms, 500 Hz held.  Figures measured on a shared 2-core
machine are noisy: rerun on a quiet one.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MUJOCO_GL", "egl")


def pct(a, q) -> float:
    return float(np.percentile(a, q)) if len(a) else float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="length of the control loop [s] (default 10)")
    ap.add_argument("--rate", type=float, default=500.0, help="client command rate [Hz] (default 500)")
    ap.add_argument("--domain", type=int, default=None, help="DDS domain (default: from the process id)")
    ap.add_argument("--no-priority", action="store_true", help="normal scheduling even as root")
    ap.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = ap.parse_args(argv)

    from cyclonedds.core import ReadCondition, SampleState, ViewState, InstanceState, WaitSet
    from cyclonedds.util import duration

    from plugins.g1_dds.crc import crc_of_c_layout
    from plugins.g1_dds.idl import TOPIC_ARM_SDK, TOPIC_LOWSTATE, LowCmd_, LowState_, MotorCmd_
    from plugins.g1_dds.joints import SLOT_OF, gains
    from plugins.g1_dds.transport import DdsLink, set_realtime

    prio = 0 if args.no_priority or not (hasattr(os, "geteuid") and os.geteuid() == 0) else 10
    domain = args.domain if args.domain is not None else 1 + (os.getpid() * 17) % 230
    cmd = [sys.executable, "-m", "lfo_bt", "emulate", "g1", "--network", "lo", "--domain", str(domain)]
    if prio:
        cmd += ["--priority", "20"]
    emu = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT)
    try:
        for line in emu.stdout:
            if "g1 emulator ready" in line:
                break
        else:
            print("emulator did not start", file=sys.stderr)
            return 1
        link = DdsLink("lo", domain, realtime_priority=prio)
        reader = link.reader(TOPIC_LOWSTATE, LowState_)
        writer = link.writer(TOPIC_ARM_SDK, LowCmd_)
        cond = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        ws = WaitSet(link.participant)
        ws.attach(cond)
        states: list[tuple[float, int, int, int, float]] = []  # (received, tick, echoed seq, cmd delay us, source)
        running = True

        def receive() -> None:
            if prio:
                set_realtime(prio)
            while running:
                ws.wait(duration(milliseconds=20))
                now = time.time()
                for s in reader.take(64):
                    if isinstance(s, LowState_):
                        states.append((now, s.tick, s.reserve[0], s.reserve[3], s.sample_info.source_timestamp * 1e-9))

        rx = threading.Thread(target=receive, daemon=True)
        rx.start()
        time.sleep(0.5)  # discovery
        if prio:
            set_realtime(prio)
        msg = LowCmd_()
        for joint, slot in SLOT_OF.items():
            if slot >= 12:
                g = gains(joint)
                msg.motor_cmd[slot] = MotorCmd_(1, 0.0, 0.0, 0.0, g.kp, g.kd, 0)
        msg.motor_cmd[29].q = 1.0
        period = 1.0 / args.rate
        sent: dict[int, float] = {}
        loop_t: list[float] = []
        n = int(args.seconds * args.rate)
        start = time.perf_counter()
        nxt = start
        for seq in range(1, n + 1):
            msg.reserve[0] = seq
            msg.crc = crc_of_c_layout(msg.c_struct())
            sent[seq] = time.time()
            writer.write(msg)
            loop_t.append(time.perf_counter())
            nxt += period
            pause = nxt - time.perf_counter()
            if pause > 0:
                time.sleep(pause)
        elapsed = time.perf_counter() - start
        time.sleep(0.2)
        running = False
        rx.join(timeout=2)
    finally:
        emu.terminate()
        tail = emu.communicate(timeout=20)[0]
    m = re.search(r"(\d+) commands applied", tail)
    applied = int(m.group(1)) if m else None
    st = np.array(states)
    recv, tick, echo, delay_us, src = (st[:, k] for k in range(5))
    first = {}
    order = np.argsort(recv)
    for k in order:  # first state reflecting each sequence number
        e = int(echo[k])
        if e and e not in first:
            first[e] = recv[k]
    rtt = []
    echoes = np.array(sorted(first))
    times = np.array([first[e] for e in echoes])
    for seq, t in sent.items():
        j = np.searchsorted(echoes, seq)
        if j < len(echoes):
            rtt.append((times[j:].min() - t) * 1e3)
    rtt = np.array(rtt)
    in_loop = (src >= min(sent.values())) & (src <= max(sent.values()))
    gaps = np.diff(np.sort(tick[in_loop]))
    states_lost = int(np.sum(np.maximum(gaps / 2 - 1, 0)))
    figures = {
        "seconds": round(elapsed, 3),
        "rtt_ms": {"p50": pct(rtt, 50), "p99": pct(rtt, 99), "max": float(rtt.max()) if len(rtt) else float("nan")},
        "cmd_to_applied_ms": {"p50": pct(delay_us[in_loop] / 1e3, 50), "p99": pct(delay_us[in_loop] / 1e3, 99)},
        "state_latency_ms": {"p50": pct((recv - src)[in_loop] * 1e3, 50), "p99": pct((recv - src)[in_loop] * 1e3, 99)},
        "control_rate_hz": n / elapsed,
        "loop_period_p99_ms": pct(np.diff(loop_t) * 1e3, 99),
        "state_rate_hz": float(in_loop.sum() / elapsed),
        "states_lost": states_lost,
        "commands_sent": n,
        "commands_lost": None if applied is None else n - applied,
        "realtime_priority": prio,
    }
    print(f"{'figure':<24}{'value':>14}")
    print(f"{'rtt p50 / p99 / max':<24}{figures['rtt_ms']['p50']:>6.2f} / {figures['rtt_ms']['p99']:.2f} / {figures['rtt_ms']['max']:.2f} ms")
    print(f"{'cmd → applied p50/p99':<24}{figures['cmd_to_applied_ms']['p50']:>6.2f} / {figures['cmd_to_applied_ms']['p99']:.2f} ms")
    print(f"{'state latency p50/p99':<24}{figures['state_latency_ms']['p50']:>6.2f} / {figures['state_latency_ms']['p99']:.2f} ms")
    print(f"{'control rate':<24}{figures['control_rate_hz']:>10.1f} Hz (loop period p99 {figures['loop_period_p99_ms']:.2f} ms)")
    print(f"{'state rate':<24}{figures['state_rate_hz']:>10.1f} Hz")
    print(f"{'states lost':<24}{states_lost:>10d}")
    print(f"{'commands lost':<24}{figures['commands_lost'] if figures['commands_lost'] is not None else '?':>10} of {n}")
    print(f"{'real-time priority':<24}{prio:>10d}")
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
