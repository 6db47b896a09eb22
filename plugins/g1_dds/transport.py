"""Cyclone DDS plumbing: one participant on a chosen interface and domain, and the QoS we use.

Why a module: the backend, the emulator, the e-stop verb, the benchmark and the tests must
all configure DDS the same way.  ``network="lo"`` restricts Cyclone to loopback (no
multicast, the only peer is 127.0.0.1) so test runs never leave the machine; any other name
is the interface that reaches the robot (e.g. ``enp3s0`` on the 192.168.123.x network).
A domain id per run keeps parallel runs apart (Unitree's robot uses domain 0).

QoS: command and state streams are *reliable* on the writer side (a reliable writer matches
readers of either kind — the robot's included) with keep-last history, and *best effort* on
the reader side: a late sample of a 500 Hz stream is worth nothing, only the newest one is.
The environment model is reliable and transient-local, so a backend that starts after the
emulator still receives it.  RPC requests and answers (the locomotion service) are reliable on
both sides, keep-last 16: a request is a decision, not a sample of a stream.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

log = logging.getLogger("lfo_bt.g1_dds")

__all__ = ["dds_config_xml", "DdsLink", "realtime", "set_realtime", "STREAM_WRITER_QOS", "STREAM_READER_QOS", "LATCHED_QOS", "RPC_QOS", "udp_bytes_waiting"]

STREAM_WRITER_QOS = Qos(Policy.Reliability.Reliable(duration(milliseconds=5)), Policy.History.KeepLast(1))
STREAM_READER_QOS = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(64))
RPC_QOS = Qos(Policy.Reliability.Reliable(duration(milliseconds=20)), Policy.History.KeepLast(16))
LATCHED_QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal, Policy.History.KeepLast(1))


def dds_config_xml(network: str) -> str:
    """A Cyclone DDS configuration bound to interface ``network`` (``lo``: loopback only)."""
    if not network or any(c in network for c in "<>&\"'"):
        raise ValueError(f"bad network interface name {network!r}")
    if network == "lo":
        discovery = "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
        multicast = "<AllowMulticast>false</AllowMulticast>"
    else:
        discovery, multicast = "", ""
    return (
        "<CycloneDDS><Domain id=\"any\"><General>"
        f"<Interfaces><NetworkInterface name=\"{network}\"/></Interfaces>{multicast}"
        "</General>"
        f"<Discovery>{discovery}</Discovery>"
        "</Domain></CycloneDDS>"
    )


def interface_exists(network: str) -> bool:
    """Whether the machine has a network interface called ``network`` (Linux)."""
    return os.path.exists(f"/sys/class/net/{network}") or not os.path.isdir("/sys/class/net")


_DOMAINS: dict[int, tuple[str, Domain]] = {}


def udp_bytes_waiting() -> int | None:
    """Bytes the kernel holds in this process's UDP receive buffers, not yet read (Linux;
    None elsewhere).  Why: Cyclone's receive thread is a thread of ours; on a loaded machine
    it can be off the CPU for 100 ms while the robot keeps sending.  Data waiting in our
    own sockets proves the robot is not silent — our process is slow — so the watchdog can
    tell the two apart (:mod:`.watchdog`)."""
    try:
        inodes = set()
        for fd in os.listdir("/proc/self/fd"):
            try:
                target = os.readlink(f"/proc/self/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
        waiting = 0
        for table in ("/proc/net/udp", "/proc/net/udp6"):
            try:
                with open(table) as f:
                    next(f, None)
                    for line in f:
                        cols = line.split()
                        if len(cols) > 9 and cols[9] in inodes:
                            waiting += int(cols[4].split(":")[1], 16)
            except FileNotFoundError:
                continue
        return waiting
    except OSError:
        return None


#: [s] the last part of a wait for a deadline that is spun, not slept (:func:`wait_until`)
SPIN_S = 3e-4


def wait_until(deadline: float, clock: Callable[[], float] = time.perf_counter) -> None:
    """Return at ``deadline`` (on ``clock``, [s]): sleep until :data:`SPIN_S` before it, spin
    the rest.  Why: a sleeping thread on a virtual machine wakes 0.05–0.3 ms late, and a robot
    step (or a command aimed at one) that starts late makes every command that waits for it
    late (``benchmarks/bench_dds.py``: round trip p99 2.02–2.47 ms sleeping, 1.54–1.68 ms so)."""
    pause = deadline - clock()
    if pause > SPIN_S:
        time.sleep(pause - SPIN_S)
    while clock() < deadline:
        pass


def set_realtime(priority: int) -> bool:
    """Round-robin real-time scheduling for the calling thread (Linux, root); False if refused."""
    try:
        os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(priority))
        return True
    except (AttributeError, PermissionError, OSError) as exc:
        log.warning("real-time priority %d refused (%s): normal scheduling", priority, exc)
        return False


@contextlib.contextmanager
def realtime(priority: int):
    """Threads started inside inherit real-time scheduling; the caller gets its own back."""
    if not priority or not hasattr(os, "sched_getscheduler"):
        yield
        return
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    ok = set_realtime(priority)
    try:
        yield
    finally:
        if ok:
            os.sched_setscheduler(0, policy, param)


def _domain(domain: int, network: str, realtime_priority: int = 0) -> Domain:
    """One configured Domain per id and process (Cyclone allows no second one): shared by
    every link in the process, which must then agree on the interface.  Its receive threads
    start with it: with ``realtime_priority`` they run round-robin real-time."""
    if domain in _DOMAINS:
        have, d = _DOMAINS[domain]
        if have != network:
            raise ValueError(f"DDS domain {domain} is already configured on {have!r} in this process, not {network!r}")
        return d
    with realtime(realtime_priority):
        d = Domain(domain, dds_config_xml(network))
        DomainParticipant(domain)  # the first participant starts the domain's threads
    _DOMAINS[domain] = (network, d)
    return d


@dataclass
class DdsLink:
    """A participant on ``domain`` bound to ``network``, with cached topics."""

    network: str
    domain: int
    realtime_priority: int = 0  #: for the domain's receive threads, if this link creates the domain
    participant: DomainParticipant = field(init=False)
    _topics: dict[str, Topic] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        if not (0 <= self.domain <= 232):
            raise ValueError(f"DDS domain id {self.domain} is outside 0..232")
        self._domain = _domain(self.domain, self.network, self.realtime_priority)
        self.participant = DomainParticipant(self.domain)

    def topic(self, name: str, data_type: Any) -> Topic:
        if name not in self._topics:
            self._topics[name] = Topic(self.participant, name, data_type)
        return self._topics[name]

    def writer(self, name: str, data_type: Any, qos: Qos = STREAM_WRITER_QOS) -> DataWriter:
        return DataWriter(self.participant, self.topic(name, data_type), qos=qos)

    def reader(self, name: str, data_type: Any, qos: Qos = STREAM_READER_QOS) -> DataReader:
        return DataReader(self.participant, self.topic(name, data_type), qos=qos)
