"""The watchdog's judgement (plugins/g1_dds/watchdog.py) on given times: a dead robot is
called stale within the limit plus a wake, a receiver that was itself held up is not fooled
into calling a live one dead, and one held up again and again still trips in the end."""

from __future__ import annotations

import pytest

pytest.importorskip("cyclonedds")

from plugins.g1_dds.watchdog import StateWatchdog

WAKE = 0.002  # the receiver's waitset timeout [s]


def run(w: StateWatchdog, t: float, until: float, states_every: float | None, wake: float = WAKE) -> float | None:
    """Wake every ``wake`` s from ``t`` to ``until``, a state every ``states_every`` s (None:
    none); the first time it is called stale, or None."""
    next_state = t
    while t < until:
        w.woke(t)
        if states_every is not None and t >= next_state:
            w.received(t)
            next_state += states_every
        if w.stale(t) is not None:
            return t
        t += wake
    return None


def test_a_robot_that_goes_silent_is_stale_just_after_the_limit():
    w = StateWatchdog(limit_s=0.05)
    assert run(w, 0.0, 1.0, states_every=0.002) is None
    w.woke(1.0)
    w.received(1.0)  # the last state
    tripped = run(w, 1.0 + WAKE, 2.0, states_every=None)
    assert tripped is not None and 0.05 < tripped - 1.0 <= 0.05 + 2 * WAKE
    assert w.stale(tripped) == pytest.approx(tripped - 1.0)


def test_a_receiver_held_up_80_ms_does_not_call_a_live_robot_stale():
    w = StateWatchdog(limit_s=0.05)
    assert run(w, 0.0, 1.0, states_every=0.002) is None
    # the GIL or the scheduler held the receiver from 1.0 to 1.08 s; the robot kept sending,
    # and what it sent is delivered a moment after the receiver runs again
    w.woke(1.08)
    assert w.stale(1.08) is None and w.held == 1
    w.woke(1.081)
    assert w.stale(1.081) is None  # still catching up: not judged yet
    w.received(1.082)
    assert run(w, 1.082, 2.0, states_every=0.002) is None
    assert 0.08 <= w.max_gap_s < 0.083


def test_a_dead_robot_behind_a_held_receiver_is_stale_once_it_runs_on_time():
    w = StateWatchdog(limit_s=0.05)
    w.woke(0.0)
    w.received(0.0)
    w.woke(0.08)  # held 80 ms, and nothing arrives any more
    assert w.stale(0.08) is None
    tripped = run(w, 0.08 + WAKE, 1.0, states_every=None)
    assert tripped is not None and tripped - 0.08 <= 0.003 + 2 * WAKE


def test_a_receiver_held_again_and_again_trips_at_the_hard_bound():
    w = StateWatchdog(limit_s=0.05, hard_extra_s=0.25)
    w.woke(0.0)
    w.received(0.0)
    tripped = run(w, 0.02, 2.0, states_every=None, wake=0.02)  # every wake late: never on time
    assert tripped is not None and 0.3 < tripped <= 0.3 + 0.02


def test_bad_settings_are_refused():
    with pytest.raises(ValueError):
        StateWatchdog(limit_s=0.005, held_s=0.010)


def test_data_waiting_in_our_sockets_defers_the_verdict_until_the_hard_bound():
    """Cyclone's receive thread starved (our process slow), the robot still talking: the
    kernel holds its packets in our sockets, and the verdict waits; once nothing waits, it trips."""
    busy = {"now": True}
    w = StateWatchdog(limit_s=0.05, hard_extra_s=0.25, link_busy=lambda: busy["now"])
    w.woke(0.0)
    w.received(0.0)
    assert run(w, WAKE, 0.2, states_every=None) is None and w.deferred > 0
    busy["now"] = False
    tripped = run(w, 0.2, 1.0, states_every=None)
    assert tripped is not None and tripped - 0.2 <= WAKE
    busy["now"] = True
    w2 = StateWatchdog(limit_s=0.05, hard_extra_s=0.25, link_busy=lambda: True)
    w2.woke(0.0)
    w2.received(0.0)
    tripped = run(w2, WAKE, 1.0, states_every=None)
    assert tripped is not None and 0.3 < tripped <= 0.3 + WAKE


def test_udp_bytes_waiting_sees_an_unread_datagram_in_this_process():
    import socket
    import sys

    from plugins.g1_dds.transport import udp_bytes_waiting

    if not sys.platform.startswith("linux"):
        pytest.skip("reads /proc")
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        a.bind(("127.0.0.1", 0))
        before = udp_bytes_waiting()
        b.sendto(b"x" * 100, a.getsockname())
        a.settimeout(1.0)
        import time

        deadline = time.monotonic() + 1.0
        while udp_bytes_waiting() == before and time.monotonic() < deadline:
            time.sleep(0.001)
        assert udp_bytes_waiting() > before
        a.recv(1000)
        assert udp_bytes_waiting() == before
    finally:
        a.close()
        b.close()
