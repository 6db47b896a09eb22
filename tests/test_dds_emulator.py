"""The g1-dds backend's safety layer against a live G1 emulator (one process for the module).

Each test leaves the robot at its start pose for the next one (:func:`park`).
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from dds_support import CLIENT_PRIORITY, ROOT, backend_options, emulator  # noqa: F401  (the fixture)

pytestmark = pytest.mark.sim
pytest.importorskip("cyclonedds")

from lfo_bt.backend import RobotFault  # noqa: E402
from plugins.g1_dds.backend import G1DdsBackend, RobotNotReady  # noqa: E402
from plugins.g1_dds.crc import crc_of_c_layout  # noqa: E402
from plugins.g1_dds.gravity import GravityModel  # noqa: E402
from plugins.g1_dds.idl import TOPIC_ARM_SDK, TOPIC_LOWSTATE, LowCmd_, LowState_, MotorCmd_  # noqa: E402
from plugins.g1_dds.joints import SLOT_OF, gains  # noqa: E402
from plugins.g1_dds.transport import DdsLink  # noqa: E402

ELBOW = "left_elbow_joint"
SHOULDER = "left_shoulder_pitch_joint"
WRIST = "left_wrist_roll_joint"


class Probe:
    """The test's own participant: reads the robot's state, writes raw commands, spies."""

    def __init__(self, domain: int):
        self.link = DdsLink("lo", domain, realtime_priority=CLIENT_PRIORITY)
        self.state = self.link.reader(TOPIC_LOWSTATE, LowState_)
        self.spy = self.link.reader(TOPIC_ARM_SDK, LowCmd_)
        self.raw = self.link.writer(TOPIC_ARM_SDK, LowCmd_)
        self.rogue_state = self.link.writer(TOPIC_LOWSTATE, LowState_)
        self._last: LowState_ | None = None
        self.body = [j for j, s in SLOT_OF.items() if s >= 12]
        self.gravity = GravityModel(self.body)

    def latest(self, timeout_s: float = 2.0) -> LowState_:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            got = self.state.take(64)
            if got:
                self._last = got[-1]
                return self._last
            time.sleep(0.002)
        raise AssertionError("no state from the emulator")

    def q(self, joint: str) -> float:
        return float(self.latest().motor_state[SLOT_OF[joint]].q)

    def hold(self, targets: dict[str, float], seconds: float, good_crc: bool = True, seq: int = 0) -> int:
        """Raw arm-SDK commands at 100 Hz (with gravity feed-forward): every waist/arm motor at
        its current position, but ``targets``."""
        st = self.latest()
        end = time.monotonic() + seconds
        n = 0
        while time.monotonic() < end:
            now = self.latest()
            tau = self.gravity.torques(np.array([now.motor_state[SLOT_OF[j]].q for j in self.body]))
            m = LowCmd_()
            for k, joint in enumerate(self.body):
                slot = SLOT_OF[joint]
                g = gains(joint)
                m.motor_cmd[slot] = MotorCmd_(1, targets.get(joint, float(st.motor_state[slot].q)), 0.0, float(tau[k]), g.kp, g.kd, 0)
            m.motor_cmd[29].q = 1.0
            m.reserve[0] = seq
            m.crc = crc_of_c_layout(m.c_struct()) + (0 if good_crc else 1)
            self.raw.write(m)
            n += 1
            time.sleep(0.01)
        return n


@pytest.fixture(scope="module")
def probe(emulator):  # noqa: F811
    return Probe(emulator.domain)


def park(probe: Probe) -> None:
    """Back to the start pose (all waist and arm joints at 0, within their ranges)."""
    probe.hold({j: 0.0 for j, s in SLOT_OF.items() if s >= 12}, 1.0)
    assert abs(probe.q(ELBOW)) < 0.05 and abs(probe.q(SHOULDER)) < 0.05


def make(emu, **kw) -> G1DdsBackend:
    return G1DdsBackend("kitchen", **backend_options(emu, weight_ramp_s=0.1, **kw))


def test_a_command_with_a_bad_crc_is_refused(emulator, probe):  # noqa: F811
    park(probe)
    before = probe.latest()
    sent = probe.hold({ELBOW: 0.5}, 0.4, good_crc=False, seq=901)
    time.sleep(0.05)
    st = probe.latest()
    q0, q1 = before.motor_state[SLOT_OF[ELBOW]].q, st.motor_state[SLOT_OF[ELBOW]].q
    assert abs(q1 - q0) < 0.02  # not applied
    assert st.reserve[1] - before.reserve[1] == sent and sent > 0 and st.reserve[0] != 901  # every one refused
    probe.hold({ELBOW: 0.5}, 0.6, good_crc=True, seq=902)
    st = probe.latest()
    assert st.motor_state[SLOT_OF[ELBOW]].q > 0.4 and st.reserve[0] == 902  # the same command, with its CRC, is
    park(probe)


def test_a_state_with_a_bad_crc_stops_the_backend_and_nothing_is_sent_after(emulator, probe):  # noqa: F811
    park(probe)
    b = make(emulator)
    try:
        b.step(10)
        bad = probe.latest()
        bad.crc ^= 0x1
        probe.rogue_state.write(bad)
        with pytest.raises(RobotFault, match=r"CRC mismatch on rt/lowstate"):
            for _ in range(100):
                b.step(1)
        rep = b.report()
        assert rep["state_crc_refused"] == 1 and "CRC" in rep["stop"]["reason"]
        b.set_joint_targets({ELBOW: 0.3})
        with pytest.raises(RobotFault):
            b.step(1)
        time.sleep(0.3)
        seqs = [m.reserve[0] for m in probe.spy.take(64)]
        assert seqs and max(seqs) == rep["stop"]["last_command_seq"]  # the stop was the last command
    finally:
        b.close()
    park(probe)


def test_a_command_over_a_joint_limit_is_clipped_and_reported_then_the_start_pose_is_checked(emulator, probe):  # noqa: F811
    park(probe)
    b = make(emulator)
    try:
        upper = b.limiter.upper[b._idx[WRIST]]
        b.set_joint_targets({WRIST: upper + 0.9})
        w = b.wait(2.0)
        assert upper - 0.1 < w.joint_positions[WRIST] <= upper + 0.01
        clip = b.report()["limits"]["position_clipped"][WRIST]
        assert clip["commands"] == 1 and clip["max_excess_rad"] == pytest.approx(0.9, abs=1e-6)
    finally:
        b.close()
    # the robot is now far from the start pose: a new run refuses to start
    with pytest.raises(RobotNotReady, match=r"far from the start pose: left_wrist_roll_joint"):
        make(emulator)
    # and the refused backend is gone: no receiver of its left to answer an e-stop
    assert not [t for t in threading.enumerate() if t.name == "g1-dds receiver" and t.is_alive()]
    park(probe)


def stream_until_stopped(b: G1DdsBackend, trigger) -> tuple[float, str]:
    """Swing the left shoulder (about 1.4 rad/s at mid-swing) until the backend stops;
    ``trigger(t)`` is called each period.  Returns the peak measured speed and the reason."""
    t, peak = 0.0, 0.0
    while True:
        q = 0.5 * (1 - np.cos(2.8 * t))  # 0 .. 1 rad
        b.set_joint_targets({SHOULDER: -float(q)})
        try:
            w = b.step(1)
        except RobotFault as exc:
            return peak, str(exc)
        peak = max(peak, abs(w.joint_velocities[SHOULDER]))
        trigger(t)
        t += 1.0 / b.control_rate
        assert t < 30.0, "no e-stop"


def test_sigint_is_a_soft_estop_that_brakes_within_100_ms(emulator, probe):  # noqa: F811
    park(probe)
    b = make(emulator)
    try:
        peak, reason = stream_until_stopped(b, lambda t: t > 0.6 and b._estop is None and os.kill(os.getpid(), signal.SIGINT))
        e = b.report()["estop"]
        assert e["source"] == "SIGINT" and "soft e-stop (SIGINT): braked in" in reason
        assert peak > 0.5 and e["braked_s"] <= 0.1
        assert np.abs(b.world().joint_velocities[SHOULDER]) < 0.1  # at rest, as the brake judges it
    finally:
        b.close()
    park(probe)


def test_lfo_bt_estop_verb_brakes_a_running_backend(emulator, probe):  # noqa: F811
    park(probe)
    b = make(emulator)
    verb = None
    try:
        def trigger(t: float) -> None:
            nonlocal verb
            if verb is None and t > 0.3:
                verb = subprocess.Popen([sys.executable, "-m", "lfo_bt", "estop", "--network", "lo", "--domain", str(emulator.domain), "--reason", "test"],
                                        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

        peak, reason = stream_until_stopped(b, trigger)
        assert "soft e-stop (lfo-bt estop: test): braked in" in reason
        assert b.report()["estop"]["braked_s"] <= 0.1, b.report()["estop"]
        out = verb.communicate(timeout=30)[0]
        assert verb.returncode == 0 and "e-stop sent" in out
    finally:
        if verb is not None and verb.poll() is None:
            verb.kill()
            verb.wait()
        b.close()
    park(probe)


def test_dry_run_prints_the_commands_and_sends_none(emulator, probe):  # noqa: F811
    park(probe)
    probe.spy.take(64)
    out = io.StringIO()
    b = make(emulator, dry_run=True, dry_run_stream=out)
    try:
        b.set_joint_targets({ELBOW: 0.1})
        b.wait(0.3)
    finally:
        b.close()
    lines = out.getvalue().splitlines()
    assert len(lines) >= 40 and all(line.startswith("dry-run #") and " rt/arm_sdk " in line for line in lines)
    assert "left_elbow_joint=+0.1000" in lines[-1]
    assert probe.spy.take(64) == [] and abs(probe.q(ELBOW)) < 0.02  # nothing reached the robot


def test_the_emulated_arm_feels_gravity_and_the_feedforward_holds_it(emulator, probe):  # noqa: F811
    park(probe)
    sag = {}
    for ff in (False, True):
        b = make(emulator, gravity_feedforward=ff)
        try:
            b.set_joint_targets({j: 0.0 for j in probe.body})
            w = b.wait(1.0)  # hold the start pose
            sag[ff] = max(abs(w.joint_positions[j]) for j in ("left_elbow_joint", "left_wrist_pitch_joint", "waist_pitch_joint"))
        finally:
            b.close()
    assert sag[False] > 0.01 and sag[True] < 0.003, sag  # without feed-forward the position servo sags
    park(probe)


def _hold_the_gil(seconds: float) -> float:
    """Sort a list of floats sized for about ``seconds``: list.sort keeps the GIL throughout
    (a long C call in the control loop, like a big IK or timing solve); returns the time held."""
    import random

    probe_list = [random.random() for _ in range(50_000)]
    t = time.perf_counter()
    probe_list.sort()
    per_item = (time.perf_counter() - t) / 50_000
    data = [random.random() for _ in range(min(5_000_000, int(seconds / max(per_item, 1e-9))))]
    t = time.perf_counter()
    data.sort()
    return time.perf_counter() - t


def test_a_control_loop_holding_the_gil_past_the_watchdog_is_not_a_stale_robot(emulator, probe):  # noqa: F811
    """The receiver cannot run while the control loop holds the GIL; what the robot sent
    meanwhile is taken when it runs again, and a live robot is not called stale."""
    park(probe)
    b = make(emulator)
    try:
        b.step(5)
        held = _hold_the_gil(0.15)
        b.step(10)
        rep = b.report()
        assert held > 0.08, f"the GIL was held only {held * 1000:.0f} ms: the test proves nothing"
        assert rep["stop"] is None and rep["receiver"]["held_up"] >= 1
        assert rep["receiver"]["max_gap_ms"] > 55, rep["receiver"]  # the receiver was held past the watchdog
    finally:
        b.close()
    park(probe)


def test_the_base_walks_through_the_locomotion_service_and_stops_when_the_client_goes_silent(emulator, probe):  # noqa: F811
    """A mobile backend's velocity command reaches the emulated locomotion service, is clipped
    to the walking limits, moves the base; a client that stops sending (a hung control loop,
    a dead link) leaves the robot walking only for the last request's duration."""
    park(probe)
    b = make(emulator, mount="mobile")
    try:
        x0 = b.world().base.pose.copy()
        b.set_base_velocity(-0.5, 0.0, 0.0)  # backwards, clear of the counter; over the limit
        b.step(int(1.0 * b.control_rate))
        w = b.world()
        assert w.base.mount == "mobile" and np.allclose(w.base.command, [-0.3, 0.0, 0.0])
        assert w.base.velocity[0] < -0.25 and x0[0] - w.base.pose[0] > 0.15
        # silent: no advance, so no request; the last one runs out after 0.3 s, then the ramp
        time.sleep(1.3)
        x1 = b.base_state().pose.copy()
        time.sleep(0.3)
        st = b.base_state()
        assert abs(st.velocity[0]) < 0.01 and abs(st.pose[0] - x1[0]) < 0.003  # standing
        # after the last request (sent at most 0.1 s before the silence): at most 0.3 s more at
        # 0.3 m/s, then the 0.6 s ramp down (0.09 m) — not 1.6 s of walking (0.48 m)
        on = w.base.pose[0] - st.pose[0]
        assert 0.1 < on < 0.09 + 0.09 + 0.04, on
        loco = b.report()["locomotion"]
        assert loco["velocity_clipped"]["forward"]["commands"] == 1 and loco["replies_refused"] == []
        assert loco["replies_ok"] >= loco["requests_sent"] - 1
        # walk back to where the next test expects the robot (a fixed mount must stand there)
        deadline = time.monotonic() + 6.0
        while time.monotonic() < deadline:
            st = b.world().base
            err = x0[0] - st.pose[0]
            if abs(err) < 0.004 and abs(st.velocity[0]) < 0.005:
                break
            v = np.sign(err) * min(0.3, np.sqrt(2 * 0.4 * abs(err)), 3.0 * abs(err))  # braking within the 0.5 m/s² ramp
            b.set_base_velocity(float(v), 0.0, 0.0)
            b.step(1)
        b.set_base_velocity(0.0, 0.0, 0.0)
        b.step(5)
    finally:
        b.close()
    park(probe)
