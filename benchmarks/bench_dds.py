"""The DDS link to the G1 emulator on loopback: round trip, control rate, packets lost.

Starts ``lfo-bt emulate g1`` once (its own process, its own DDS domain), then runs ``--runs``
client windows of ``--seconds`` each and prints one table row per window.  Each client sends
``LowCmd_`` on ``rt/arm_sdk`` (CRC set, holding the start pose, a sequence number in
``reserve[0]``) at ``--rate`` Hz; its receiver thread blocks on a DDS waitset and timestamps
every ``LowState_`` (which echoes the sequence number of the last command the emulator
applied, and how long it waited to be applied).

Three ways of clocking the client (``--clock``; default ``all``: state, tick, timer):

* ``state`` — the robot's state stream is the clock, as a real-time controller on a robot
  runs: on each state, the receiver sends the next command at once (at 500 Hz every state,
  at 250 Hz every second one).  A command then reaches the emulator before its next physics
  step, so the state after that step reflects it: the round trip is at most one robot period
  unless a step is missed (``late`` counts those).
* ``tick`` — phase-locked to the robot's tick: on each state, the command goes out
  ``--lead-ms`` (default 1.0 ms) before the emulator's next step is due, so it waits only that long
  to be applied.  When a step is due comes from the robot's clock: ``LowState_.tick`` [ms]
  maps to our clock by the smallest (source time − tick) of the last 0.5 s (the steps that
  were not published late), plus one period.  The round trip is then the
  link's and the step's own time plus the lead — what a controller that aims its commands
  at the robot's tick gets.  (Same machine, same clock; across machines the offset would be
  estimated from the stream, as the backend's report does.)
* ``timer`` — a free-running 500 Hz timer, unaligned with the robot's: a command waits for
  the emulator's next step from wherever it lands in the period (0–2 ms, slowly drifting
  between runs): the round trip's spread is that phase, not the link.

Figures per window:

* ``rtt`` p50/p99/max [ms] — command written → first state that reflects it (echoes its
  sequence number or a later one).  It includes the wait for the emulator's next 2 ms step.
* ``apply`` p50/p99 [ms] — written → applied by the emulator (its ``reserve[3]``).
* ``lat`` p50 [ms] — a state's source time → received here (one machine, one clock).
* ``rate`` — commands per second achieved; ``late`` — commands not reflected in the state
  right after the one that triggered them (state and tick clocks: applied a step late, or
  overtaken by the next command in the same step); ``lost`` — states lost (gaps in the tick) /
  commands never applied (their sequence numbers neither echoed nor overtaken).

As root, both sides run real-time round-robin (``--priority``, as the tests do); otherwise
normal scheduling.  Usage: ``nice python benchmarks/bench_dds.py [--runs 3] [--seconds 10]
[--rate 500] [--clock all|state|tick|timer] [--json]``.  Targets: rtt p99 ≤ 2 ms, 500 Hz held.
Figures measured on a shared 2-core machine are noisy: rerun on a quiet one.
"""

from __future__ import annotations

import argparse
import collections
import gc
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


ROBOT_PERIOD_S = 0.002  # the emulator's physics step and LowState_ period (500 Hz)


def pct(a, q) -> float:
    return float(np.percentile(a, q)) if len(a) else float("nan")


class Client:
    """One client window: a writer, a waitset receiver, the records of both."""

    def __init__(self, link, writer, reader, rate_hz: float, clock: str, prio: int, seq0: int, lead_s: float = 0.0006):
        from plugins.g1_dds.idl import LowCmd_, MotorCmd_
        from plugins.g1_dds.joints import SLOT_OF, gains

        self.writer, self.reader, self.link = writer, reader, link
        self.rate_hz, self.clock, self.prio = rate_hz, clock, prio
        self.msg = LowCmd_()
        for joint, slot in SLOT_OF.items():
            if slot >= 12:
                g = gains(joint)
                self.msg.motor_cmd[slot] = MotorCmd_(1, 0.0, 0.0, 0.0, g.kp, g.kd, 0)
        self.msg.motor_cmd[29].q = 1.0
        self.seq = seq0
        self.first_seq = seq0 + 1
        self.sent: dict[int, float] = {}  # seq -> written [s, perf_counter]
        self.trigger_tick: dict[int, int] = {}  # seq -> tick of the state that triggered it (state clock)
        self.states: list[tuple[float, int, int, int, float]] = []  # (received, tick, echoed seq, apply delay us, source latency s)
        self.every = max(1, round(500.0 / rate_hz))
        self.lead_s = lead_s
        self.send_late_ms: list[float] = []  # tick clock: sent this much after the planned time [ms]
        self.grid: collections.deque[float] = collections.deque(maxlen=250)  # source time - robot tick [s]
        self.n_states = 0
        self.limit = 0
        self.running = True

    def send(self, trigger_tick: int | None = None) -> None:
        from plugins.g1_dds.crc import crc_of_c_layout

        self.seq += 1
        self.msg.reserve[0] = self.seq
        self.msg.crc = crc_of_c_layout(self.msg.c_struct())
        t = time.perf_counter()
        self.writer.write(self.msg)
        self.sent[self.seq] = t
        if trigger_tick is not None:
            self.trigger_tick[self.seq] = trigger_tick

    def receive(self) -> None:
        from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
        from cyclonedds.util import duration

        from plugins.g1_dds.idl import LowState_
        from plugins.g1_dds.transport import set_realtime, wait_until

        if self.prio:
            set_realtime(self.prio)
        ws = WaitSet(self.link.participant)
        cond = ReadCondition(self.reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        ws.attach(cond)
        timeout = duration(milliseconds=20)
        while self.running:
            ws.wait(timeout)
            now = time.perf_counter()
            wall = time.time()
            newest = None
            for s in self.reader.take(64):
                if isinstance(s, LowState_):
                    src = s.sample_info.source_timestamp * 1e-9
                    self.states.append((now, s.tick, s.reserve[0], s.reserve[3], wall - src))
                    self.grid.append(src - s.tick / 1000.0)
                    newest = s
            if newest is not None and self.clock in ("state", "tick") and len(self.sent) < self.limit:
                self.n_states += 1
                if self.n_states % self.every == 0:
                    if self.clock == "tick":  # just before the robot's next step is due
                        due = min(self.grid) + newest.tick / 1000.0 + ROBOT_PERIOD_S
                        wait_until(due - self.lead_s, time.time)  # sleep, then spin the last part: a sleeper wakes late
                        self.send_late_ms.append((time.time() - (due - self.lead_s)) * 1000.0)
                    self.send(newest.tick)
        ws.detach(cond)

    def run(self, seconds: float) -> dict:
        from plugins.g1_dds.transport import set_realtime

        n = int(seconds * self.rate_hz)
        self.limit = n if self.clock in ("state", "tick") else 0
        rx = threading.Thread(target=self.receive, daemon=True)
        rx.start()
        start = time.perf_counter()
        if self.clock == "timer":
            if self.prio:
                set_realtime(self.prio)
            period = 1.0 / self.rate_hz
            nxt = start
            for _ in range(n):
                self.send()
                nxt += period
                pause = nxt - time.perf_counter()
                if pause > 0:
                    time.sleep(pause)
        else:
            deadline = start + seconds * 3 + 5
            while len(self.sent) < n and time.perf_counter() < deadline:
                time.sleep(0.01)
        times = sorted(self.sent.values())
        elapsed = (times[-1] - times[0]) * len(times) / max(1, len(times) - 1) if len(times) > 1 else float("nan")
        time.sleep(0.1)
        self.running = False
        rx.join(timeout=2)
        return self.figures(elapsed)

    def figures(self, elapsed: float) -> dict:
        st = np.array(self.states) if self.states else np.zeros((0, 5))
        recv, tick, echo, delay_us, lat = (st[:, k] for k in range(5))
        seqs = np.array(sorted(self.sent))
        t_sent = np.array([self.sent[s] for s in seqs])
        in_run = (echo >= self.first_seq)  # states after the first command of this window was applied
        # first state reflecting each command: the first whose echo >= seq
        order = np.argsort(recv, kind="stable")
        r_sorted, e_sorted, k_sorted = recv[order], echo[order], tick[order]
        run_max = np.maximum.accumulate(e_sorted) if len(e_sorted) else e_sorted
        j = np.searchsorted(run_max, seqs, side="left")
        ok = j < len(run_max)
        rtt = (r_sorted[j[ok]] - t_sent[ok]) * 1e3
        reflect_tick = k_sorted[j[ok]]
        echoed = set(int(e) for e in echo)
        # a command never applied: not echoed and overtaken by none applied after it
        last_applied = int(echo.max()) if len(echo) else 0
        never = [s for s in seqs if s not in echoed and s > last_applied]
        late = 0
        if self.clock in ("state", "tick"):
            for s, rt in zip(seqs[ok], reflect_tick):
                trig = self.trigger_tick.get(int(s))
                if trig is not None and rt > trig + 2:  # not in the state right after the one it answered
                    late += 1
        ticks = np.sort(tick[in_run])
        gaps = np.diff(ticks)
        return {
            "clock": self.clock,
            "rtt_ms": {"p50": pct(rtt, 50), "p99": pct(rtt, 99), "max": float(rtt.max()) if len(rtt) else float("nan")},
            "apply_ms": {"p50": pct(delay_us[in_run] / 1e3, 50), "p99": pct(delay_us[in_run] / 1e3, 99)},
            "state_latency_ms": {"p50": pct(lat[in_run] * 1e3, 50), "p99": pct(lat[in_run] * 1e3, 99)},
            "control_rate_hz": len(seqs) / elapsed if elapsed == elapsed else float("nan"),
            "commands_sent": int(len(seqs)),
            "late": late if self.clock in ("state", "tick") else None,
            "send_late_ms": {"p50": pct(self.send_late_ms, 50), "p99": pct(self.send_late_ms, 99),
                             "over_0_3": int(np.sum(np.array(self.send_late_ms) > 0.3))} if self.send_late_ms else None,
            "states_lost": int(np.sum(np.maximum(gaps / 2 - 1, 0))),
            "commands_lost": len(never),
        }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="client windows per clock (default 3)")
    ap.add_argument("--seconds", type=float, default=10.0, help="length of each window [s] (default 10)")
    ap.add_argument("--rate", type=float, default=500.0, help="client command rate [Hz] (default 500)")
    ap.add_argument("--clock", choices=["all", "state", "tick", "timer"], default="all", help="how the client is clocked (default all)")
    ap.add_argument("--lead-ms", type=float, default=1.0, help="tick clock: send this long before the robot's next step [ms] (default 1.0)")
    ap.add_argument("--domain", type=int, default=None, help="DDS domain (default: from the process id)")
    ap.add_argument("--no-priority", action="store_true", help="normal scheduling even as root")
    ap.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = ap.parse_args(argv)

    from plugins.g1_dds.idl import TOPIC_ARM_SDK, TOPIC_LOWSTATE, LowCmd_, LowState_
    from plugins.g1_dds.transport import DdsLink

    prio = 0 if args.no_priority or not (hasattr(os, "geteuid") and os.geteuid() == 0) else 10
    domain = args.domain if args.domain is not None else 1 + (os.getpid() * 17) % 230
    cmd = [sys.executable, "-m", "lfo_bt", "emulate", "g1", "--network", "lo", "--domain", str(domain)]
    if prio:
        cmd += ["--priority", "20"]
    emu = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT)
    rows: list[dict] = []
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
        time.sleep(0.5)  # discovery
        for _ in reader.take(64):
            pass
        gc.collect()
        gc.freeze()  # collections then scan only what the windows allocate (the emulator does the same)
        clocks = ["state", "tick", "timer"] if args.clock == "all" else [args.clock]
        seq = 0
        for clock in clocks:
            for k in range(args.runs):
                c = Client(link, writer, reader, args.rate, clock, prio, seq, lead_s=args.lead_ms / 1000.0)
                f = c.run(args.seconds)
                seq = c.seq
                f["run"] = k + 1
                rows.append(f)
                time.sleep(0.2)
    finally:
        emu.terminate()
        tail = emu.communicate(timeout=20)[0]
    hdr = f"{'run':>3} {'clock':<6} {'rtt p50':>8} {'p99':>6} {'max':>6} {'apply p50':>10} {'p99':>6} {'lat p50':>8} {'rate Hz':>8} {'late':>5} {'lost st/cmd':>12}"
    print(f"rtt/apply/lat in ms; {args.seconds:g} s per run at {args.rate:g} Hz; real-time priority {prio}")
    print(hdr)
    for f in rows:
        late = "-" if f["late"] is None else str(f["late"])
        print(f"{f['run']:>3} {f['clock']:<6} {f['rtt_ms']['p50']:>8.2f} {f['rtt_ms']['p99']:>6.2f} {f['rtt_ms']['max']:>6.2f} "
              f"{f['apply_ms']['p50']:>10.2f} {f['apply_ms']['p99']:>6.2f} {f['state_latency_ms']['p50']:>8.2f} "
              f"{f['control_rate_hz']:>8.1f} {late:>5} {str(f['states_lost']) + '/' + str(f['commands_lost']):>12}")
    stop_line = next((ln for ln in tail.splitlines() if "emulator stopped" in ln), "")
    m = re.search(r"(\d+) commands applied", stop_line)
    sent = sum(f["commands_sent"] for f in rows)
    if m:
        print(f"commands sent {sent}, applied by the emulator {m.group(1)}: {sent - int(m.group(1))} lost over all runs")
    print(stop_line)
    if args.json:
        print(json.dumps({"runs": rows, "realtime_priority": prio, "emulator": stop_line}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
