"""The ``g1-dds`` backend: a Unitree G1 (or its emulator) over DDS, behind the Backend protocol.

The decoder sees the same :class:`~lfo_bt.backend.Backend` as in MuJoCo.  Underneath, a real
robot is different in four ways, and this module is where each is handled:

* **State arrives on its own.**  A receiver thread, blocked on a DDS waitset (the GIL free
  while it waits), takes every ``LowState_`` (500 Hz on the robot) the moment it arrives,
  checks its CRC and keeps the newest; :meth:`world` combines it with the newest
  scene state of the perception source (``ground-truth`` for the emulator) and forward
  kinematics for the palms.  ``WorldState.time`` is the robot's clock (``LowState_.tick``).
* **Time is the robot's.**  :meth:`step` sends the current targets, then waits until the
  robot's clock has advanced one control period; a late caller (a long IK solve) is not
  followed by a burst of catch-up periods.
* **Things go wrong.**  The receiver watches the newest state's age, on our clock from when
  it took it, and judged only while the receiver itself runs on time (:mod:`.watchdog`: a
  loaded machine that held the receiver up is not a dead robot): older than ``watchdog_ms``
  (50 ms), or a CRC mismatch, and the backend sends one last command that holds
  the last commanded pose, closes its writers for good, and the next :meth:`step` raises
  :class:`~lfo_bt.backend.RobotFault` ("robot state stale: 73 ms ...").  A soft e-stop
  (SIGINT, or ``lfo-bt estop`` on the ``rt/lfo_bt/estop`` topic) brakes at once — hold the
  measured pose, zero velocity — until the joints rest, then faults the same way.
* **Commands are checked.**  :mod:`.safety` clips position, velocity and torque and counts
  it; a rate limiter caps the command rate; :meth:`reset` refuses to start when the robot is
  far from the start pose, and ramps the arm-SDK weight in from 0 so nothing jumps.

**The base walks through Unitree's locomotion service.**  With ``mount="mobile"`` (the
default of ``lfo-bt run``) the backend is a :class:`~lfo_bt.backend.MobileBase`:
:meth:`set_base_velocity` is clipped to the G1 walking limits and sent as rate-limited
``SetVelocity`` requests with a short duration (:mod:`.loco`), so a lost link stops the
walking by itself; a refused request, like a stale state, stops the run.  The base pose
(``WorldState.base``) comes from the perception source — the emulator's ground truth; on a
robot it would be odometry or localization.

``dry_run=True`` sends nothing: every command is printed instead (the robot does not move, so
a task stops at its first guard that needs the world to change).
"""

from __future__ import annotations

import collections
import logging
import math
import signal
import sys
import threading
import time
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from lfo_bt.backend import BaseState, RobotFault, WorldState, hand_closure
from lfo_bt.errors import BadInput, TaskFailure
from lfo_bt.motion.ik import base_q_from_world
from lfo_bt.motion.kinematics import BASE_JOINTS, CONTROLLED_JOINTS, PALM_FRAME, load_kinematics, pose_matrix
from lfo_bt.robot import check_mount

from plugins.g1_dds.crc import crc_of_c_layout
from plugins.g1_dds.gravity import GravityModel
from plugins.g1_dds.idl import (
    ARM_SDK_WEIGHT_SLOT,
    TOPIC_ARM_SDK,
    TOPIC_LOWCMD,
    TOPIC_LOWSTATE,
    HandCmd_,
    LowCmd_,
    LowState_,
    MotorCmd_,
    HandState_,
    hand_cmd_topic,
    hand_state_topic,
    new_hand_cmd,
)
from plugins.g1_dds.idl_api import TOPIC_LOCO_REQUEST, TOPIC_LOCO_RESPONSE, Request_, Response_
from plugins.g1_dds.idl_truth import EStop_
from plugins.g1_dds.loco import LocoClient
from plugins.g1_dds.joints import ALL_COMMANDED, HAND_ORDER, SLOT_OF, dex3_mode, gains
from plugins.g1_dds.perception import PerceptionFault, perception_sources
from plugins.g1_dds.safety import CommandLimiter, RateLimiter
from plugins.g1_dds.transport import RPC_QOS, DdsLink, interface_exists, set_realtime, udp_bytes_waiting
from plugins.g1_dds.watchdog import StateWatchdog

__all__ = ["G1DdsBackend", "RobotNotReady", "TOPIC_ESTOP", "make_backend"]

log = logging.getLogger("lfo_bt.g1_dds")

TOPIC_ESTOP = "rt/lfo_bt/estop"
_REST_SPEED = 0.1  # [rad/s] every waist and arm joint slower than this: braked
BRAKE_S = 0.05  # [s] the soft e-stop's braking curve: any speed to rest in this time
BRAKE_DAMPING = 3.0  # × kd while braking and holding after: the arm's rebound dies out fast
RECEIVER_WAKE_S = 0.002  # [s] the receiver wakes at least this often (at once when a message comes)
RECEIVER_HELD_S = 0.010  # [s] a longer gap between wakes: the receiver itself was held up (watchdog.py)
RECEIVER_CONFIRM_S = 0.003  # [s] on time again this long before it may call the robot stale
WATCHDOG_HARD_EXTRA_S = 0.25  # [s] stale beyond watchdog + this trips even a receiver held up again and again
SWITCH_INTERVAL_S = 0.001  # [s] the interpreter's GIL hand-over interval while a backend runs (Python's default: 5 ms)


class RobotNotReady(RobotFault):
    """The robot cannot be started: no state, or far from the start pose."""


class G1DdsBackend:
    """See the module docstring; the contract is :class:`lfo_bt.backend.Backend`."""

    name = "g1-dds"

    def __init__(self, scene: str = "kitchen", seed: int | None = None, randomize: bool = False, *,
                 network: str = "lo", domain: int = 0, dry_run: bool = False, mode: str = "arm_sdk",
                 perception: str = "ground-truth", control_rate: float = 125.0, watchdog_ms: float = 50.0,
                 start_tolerance_rad: float = 0.1, weight_ramp_s: float = 1.0, connect_timeout_s: float = 5.0,
                 max_command_rate_hz: float = 500.0, handle_sigint: bool = True, dry_run_stream: TextIO | None = None,
                 realtime_priority: int = 0, gravity_feedforward: bool = True, mount: str = "fixed",
                 loco_rate_hz: float = 50.0, loco_duration_s: float = 0.3):
        if seed is not None or randomize:
            raise BadInput("--seed/--randomize", "the g1-dds backend runs in the robot's world; give the seed to `lfo-bt emulate`")
        if mode not in ("arm_sdk", "lowcmd"):
            raise BadInput("mode", f"must be 'arm_sdk' (the robot balances) or 'lowcmd' (debug mode), not {mode!r}")
        if not interface_exists(network):
            raise BadInput("--network", f"no network interface {network!r} on this machine")
        if not (0 <= int(domain) <= 232):
            raise BadInput("--domain", f"{domain} is outside 0..232")
        self.mount = check_mount(mount)
        for key, v in (("control_rate", control_rate), ("watchdog_ms", watchdog_ms), ("max_command_rate_hz", max_command_rate_hz),
                       ("loco_rate_hz", loco_rate_hz), ("loco_duration_s", loco_duration_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise BadInput(key, f"must be a positive number, not {v!r}")
        self.scene = scene
        self.network, self.domain, self.mode, self.dry_run = network, int(domain), mode, bool(dry_run)
        self.control_rate = float(control_rate)
        self.watchdog_s = watchdog_ms / 1000.0
        self.start_tolerance_rad = start_tolerance_rad
        self.weight_ramp_s = weight_ramp_s
        self.connect_timeout_s = connect_timeout_s
        self._dry_out = dry_run_stream or sys.stdout
        self._names = ALL_COMMANDED
        self._idx = {n: i for i, n in enumerate(self._names)}
        self._ctrl = np.array([self._idx[n] for n in CONTROLLED_JOINTS])
        self._slots = [(SLOT_OF[n], self._idx[n]) for n in CONTROLLED_JOINTS]
        self._hand_idx = {s: [self._idx[n] for n in HAND_ORDER[s]] for s in ("left", "right")}
        self._gains = [gains(n) for n in self._names]
        self.limiter = CommandLimiter(self._names)
        self.gravity = GravityModel(self._names) if gravity_feedforward else None
        self.rate = RateLimiter(max_command_rate_hz)
        self._lock = threading.RLock()
        self._new_state = threading.Condition(self._lock)
        # the link; with realtime_priority, Cyclone's receive threads (created with the
        # participant, inheriting the creator's policy) and our receiver run round-robin
        # real-time, so a loaded machine cannot hold the robot's state back past the watchdog
        self.realtime_priority = int(realtime_priority)
        self.link = DdsLink(network, self.domain, realtime_priority=self.realtime_priority)
        self._cmd_topic = TOPIC_ARM_SDK if mode == "arm_sdk" else TOPIC_LOWCMD
        self._state_reader = self.link.reader(TOPIC_LOWSTATE, LowState_)
        self._estop_reader = self.link.reader(TOPIC_ESTOP, EStop_)
        self._hand_readers = {s: self.link.reader(hand_state_topic(s), HandState_) for s in ("left", "right")}
        self.hand_states_received = {"left": 0, "right": 0}
        self._cmd_writer = None if self.dry_run else self.link.writer(self._cmd_topic, LowCmd_)
        self._hand_writers = {} if self.dry_run else {s: self.link.writer(hand_cmd_topic(s), HandCmd_) for s in ("left", "right")}
        # the locomotion service (a mobile mount): velocity requests, their answers
        self.loco: LocoClient | None = None
        if self.mount == "mobile":
            if 1.0 / loco_rate_hz >= loco_duration_s:
                raise BadInput("loco_duration_s", f"{loco_duration_s} s must be longer than one request period (1/{loco_rate_hz:g} Hz)")
            self._loco_writer = None if self.dry_run else self.link.writer(TOPIC_LOCO_REQUEST, Request_, qos=RPC_QOS)
            self._loco_reader = self.link.reader(TOPIC_LOCO_RESPONSE, Response_, qos=RPC_QOS)
            self.loco = LocoClient(self._send_loco, min_interval_s=1.0 / loco_rate_hz,
                                   refresh_s=max(1.0 / loco_rate_hz, loco_duration_s / 3), duration_s=loco_duration_s)
        sources = perception_sources()
        if perception not in sources:
            raise BadInput("perception", f"unknown perception source {perception!r}; known: {', '.join(sorted(sources))}")
        self.perception = sources[perception](self.link, closures=lambda: dict(self._closure))
        self.kin = None  # loaded at reset, for the mount the robot reports
        # state
        self._state: LowState_ | None = None
        held = min(RECEIVER_HELD_S, self.watchdog_s / 2)
        self.watch = StateWatchdog(self.watchdog_s, held, min(RECEIVER_CONFIRM_S, held / 2), WATCHDOG_HARD_EXTRA_S,
                                   link_busy=lambda: bool(udp_bytes_waiting()))
        self._latency_ms: collections.deque[float] = collections.deque(maxlen=20000)  # source time -> taken [ms]
        self._ticks: list[int] = []
        self.states_received = 0
        self.states_lost = 0
        self.crc_refused = 0
        self._last_tick: int | None = None
        self._ages_ms: list[float] = []
        self._q = np.zeros(len(self._names))
        self._dq = np.zeros(len(self._names))
        self._target = np.zeros(len(self._names))  # desired, position-clipped [rad]
        self._sent = np.zeros(len(self._names))  # last sent (after the limits)
        self._sent_wall = time.monotonic()
        self._closure = {"right": 0.0, "left": 0.0}
        self._weight = 0.0
        self._mode_machine = 0
        self._seq = 0
        self.commands_sent = 0
        self.commands_suppressed = 0  # asked for after the stop
        self._fault: str | None = None
        self._stop_wall: float | None = None
        self.stop_seq: int | None = None  #: sequence number (LowCmd_.reserve[0]) of the last command, the stop
        self._estop: dict[str, Any] | None = None
        self._t0_tick = 0
        self._due_tick: float = 0.0
        self._world: WorldState | None = None
        self._world_key: tuple | None = None
        self._prev_sigint = None
        self._handle_sigint = handle_sigint
        try:
            self.environment = self.perception.environment(connect_timeout_s)
        except TimeoutError as exc:
            raise RobotNotReady(f"{exc} (domain {self.domain}, network {network}): is `lfo-bt emulate g1 --domain {self.domain}` "
                                f"running, or a perception source other than {perception!r} meant?") from None
        self._T_world_mount = pose_matrix(self.environment.robot.base_position, self.environment.robot.base_quaternion)
        self._running = True
        # the control loop (Python: IK, timing, the tree) and the receiver share the GIL: a
        # shorter hand-over interval lets the receiver in within ~1 ms of a state's arrival
        self._prev_switch = sys.getswitchinterval()
        sys.setswitchinterval(min(self._prev_switch, SWITCH_INTERVAL_S))
        self._receiver = threading.Thread(target=self._receive_loop, name="g1-dds receiver", daemon=True)
        self._receiver.start()
        try:
            self.reset()
        except BaseException:
            self.close()  # a backend that did not start must not linger (its receiver would answer e-stops)
            raise

    # --- receiving ----------------------------------------------------------------------------
    def _receive_loop(self) -> None:
        """The receiver thread: blocks on a DDS waitset (the GIL is released while it waits), so
        it wakes the moment a state arrives, not on a polling tick the control loop can delay."""
        if self.realtime_priority:
            set_realtime(self.realtime_priority)
        from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
        from cyclonedds.util import duration

        mask = SampleState.Any | ViewState.Any | InstanceState.Any
        ws = WaitSet(self.link.participant)
        readers = [self._state_reader, self._estop_reader, *self._hand_readers.values()]
        if self.loco is not None:
            readers.append(self._loco_reader)
        conds = [ReadCondition(r, mask) for r in readers]
        for c in conds:
            ws.attach(c)
        timeout = duration(seconds=RECEIVER_WAKE_S)
        while self._running:
            try:
                ws.wait(timeout)
                self._poll()
            except Exception as exc:  # never die silently: a dead receiver is a stale robot
                log.exception("receiver failed")
                self._trip(f"receiver failed: {type(exc).__name__}: {exc}")
                return
        for c in conds:
            ws.detach(c)

    def _poll(self) -> None:
        # Staleness is measured on our clock, by this thread (plugins/g1_dds/watchdog.py):
        # `now` is taken when it wakes, before the take, and a state's receive time is the
        # wake that took it; a receiver that was itself held up does not judge the robot until
        # it has run on time again for a few ms.
        now = time.monotonic()
        self.watch.woke(now)
        samples = [m for m in self._state_reader.take(64) if isinstance(m, LowState_)]  # not a writer's goodbye
        wall = time.time()
        with self._lock:
            for s in samples:
                if crc_of_c_layout(s.c_struct()) != s.crc:
                    self.crc_refused += 1
                    self._trip(f"CRC mismatch on {TOPIC_LOWSTATE} (tick {s.tick} ms): state refused")
                    return
                if self._last_tick is not None:
                    dtick = s.tick - self._last_tick
                    if dtick <= 0:
                        continue  # an old sample, out of order: the newer one is kept
                    if dtick > 2:
                        self.states_lost += dtick // 2 - 1
                self._last_tick = s.tick
                self._state = s
                self.watch.received(now)
                self._latency_ms.append((wall - s.sample_info.source_timestamp * 1e-9) * 1000.0)
                self.states_received += 1
            if samples and self._state is not None:
                ms = self._state.motor_state
                for slot, i in self._slots:
                    self._q[i], self._dq[i] = ms[slot].q, ms[slot].dq
                self._mode_machine = self._state.mode_machine
                self._new_state.notify_all()
            if self._state is not None and self._fault is None:
                age = self.watch.stale(now)
                if age is not None:
                    self._trip(f"robot state stale: {age * 1000:.1f} ms since the last {TOPIC_LOWSTATE} (watchdog {self.watchdog_s * 1000:.0f} ms)")
                    return
        for side, reader in self._hand_readers.items():
            hs = [m for m in reader.take(16) if isinstance(m, HandState_)]
            if hs:
                newest = hs[-1].motor_state
                with self._lock:
                    for k, i in enumerate(self._hand_idx[side][: len(newest)]):
                        self._q[i], self._dq[i] = newest[k].q, newest[k].dq
                    self.hand_states_received[side] += len(hs)
        if self.loco is not None:
            for m in [m for m in self._loco_reader.take(16) if isinstance(m, Response_)]:
                with self._lock:
                    refused = self.loco.on_response(m)
                if refused is not None:
                    self._trip(f"locomotion service refused SetVelocity request {refused[0]} (status {refused[1]}): base stopped")
        for m in [m for m in self._estop_reader.take(8) if isinstance(m, EStop_)]:
            if zlib.crc32(m.reason.encode()) & 0xFFFFFFFF != m.crc:
                log.warning("e-stop message with a bad CRC ignored")
                continue
            self.estop(f"lfo-bt estop: {m.reason}" if m.reason else "lfo-bt estop")
        if self._estop is not None and self._estop.get("braked_s") is None and self._fault is None:
            self._brake_tick(samples)

    # --- stopping -----------------------------------------------------------------------------
    def _trip(self, reason: str) -> None:
        """Safe stop: one command holding the last commanded pose, then nothing, ever."""
        with self._lock:
            if self._fault is not None:
                return
            log.error("safe stop: %s", reason)
            if self._estop is None or self._estop.get("braked_s") is None:
                self._publish(self._sent.copy(), final=True)
            if self.loco is not None:
                self.loco.stop()  # stand still (a dead link: the request's duration stops it anyway)
            self._fault = reason
            self._stop_wall = time.monotonic()
            self.stop_seq = self._seq
            self._new_state.notify_all()

    def estop(self, source: str = "SIGINT") -> None:
        """Soft e-stop: brake now, every joint from its measured speed to rest in
        :data:`BRAKE_S` at constant deceleration (position and velocity commanded, so the
        motor law tracks the braking curve), then hold where it stopped."""
        with self._lock:
            if self._estop is not None or self._fault is not None:
                return
            if self.commands_sent == 0:  # never took control: nothing of ours to brake
                self._fault = f"soft e-stop ({source}) before the first command"
                return
            tick = self._state.tick if self._state is not None else 0
            v0 = self._dq.copy()
            v0[[i for idx in self._hand_idx.values() for i in idx]] = 0.0  # the hands hold their targets
            q0 = self._q.copy()
            hands = [i for idx in self._hand_idx.values() for i in idx]
            q0[hands] = self._sent[hands]
            self._estop = {"source": source, "requested_tick_ms": int(tick), "braked_s": None, "q0": q0, "v0": v0,
                           "t0": time.monotonic()}
            log.warning("soft e-stop (%s): braking", source)
            if self.loco is not None:
                self.loco.stop()  # the locomotion service ramps the base down at its own limits
            self._brake_command()

    def _brake_command(self) -> None:
        e = self._estop
        t = min(time.monotonic() - e["t0"], BRAKE_S)
        a = e["v0"] / BRAKE_S
        q = e["q0"] + e["v0"] * t - 0.5 * a * t * t
        self._target = q.copy()
        now = time.monotonic()
        e["max_gap_s"] = max(e.get("max_gap_s", 0.0), now - e.get("last_s", now))
        e["last_s"] = now
        e["commands"] = e.get("commands", 0) + 1
        self._publish(q, brake=True, dq=e["v0"] - a * t)

    def _brake_tick(self, samples: list[LowState_] = ()) -> None:
        """One receiver wake while braking: at rest yet?  Judged on every state taken, in the
        robot's ticks, so a receiver held up (the GIL, the scheduler) reports when the robot
        came to rest, not when we looked."""
        with self._lock:
            e = self._estop
            if e is None or self._state is None:
                return
            for st in sorted(samples, key=lambda m: m.tick):
                ts = (st.tick - e["requested_tick_ms"]) / 1000.0
                if ts > BRAKE_S and all(abs(st.motor_state[slot].dq) < _REST_SPEED for slot, _ in self._slots):
                    e["braked_s"] = ts
                    self._trip(f"soft e-stop ({e['source']}): braked in {ts * 1000:.0f} ms")
                    return
            t = (self._state.tick - e["requested_tick_ms"]) / 1000.0
            if t > BRAKE_S and np.all(np.abs(self._dq[self._ctrl]) < _REST_SPEED):
                e["braked_s"] = t
                self._trip(f"soft e-stop ({e['source']}): braked in {t * 1000:.0f} ms")
            elif t > 1.0:
                e["braked_s"] = t
                self._trip(f"soft e-stop ({e['source']}): not at rest after {t:.1f} s")
            else:
                k = int(np.argmax(np.abs(self._dq[self._ctrl])))
                e["last_moving"] = (CONTROLLED_JOINTS[k], round(float(self._dq[self._ctrl][k]), 3), int(t * 1000))
                self._brake_command()

    def _on_sigint(self, signum, frame) -> None:  # noqa: ARG002
        if self._estop is not None or self._fault is not None:
            if callable(self._prev_sigint):
                self._prev_sigint(signum, frame)
            return
        self.estop("SIGINT")

    # --- sending ------------------------------------------------------------------------------
    def _publish(self, target: np.ndarray, final: bool = False, brake: bool = False, dq: np.ndarray | None = None) -> bool:
        """Limit and send one body command and both hand commands; False if not sent."""
        with self._lock:
            if self._fault is not None:
                self.commands_suppressed += 1
                return False
            now = time.monotonic()
            if not (final or brake) and not self.rate.allow(now):
                return False
            # the velocity bound is per control period: back-to-back sends (a late cycle) are
            # not a speed-up, the robot follows each target for a period at least
            dt = max(now - self._sent_wall, 1.0 / self.control_rate)
            g = self.gravity.torques(self._q) if self.gravity is not None else None  # at the measured pose
            if brake or final:
                q = np.array(target, float)  # the stop is never rate- or velocity-limited
                tau = np.zeros_like(q) if g is None else np.clip(g, -self.limiter.tau_max, self.limiter.tau_max)
            else:
                q, tau = self.limiter.limit(target, self._sent, dt, self._q, self._dq, tau_ff=g)
            self._sent, self._sent_wall = q, now
            msg = LowCmd_()
            msg.mode_machine = self._mode_machine
            self._seq += 1
            msg.reserve[0] = self._seq & 0xFFFFFFFF
            kd_scale = BRAKE_DAMPING if brake else 1.0
            for slot, i in self._slots:
                g = self._gains[i]
                msg.motor_cmd[slot] = MotorCmd_(1, float(q[i]), 0.0 if dq is None else float(dq[i]), float(tau[i]), g.kp, g.kd * kd_scale, 0)
            if self.mode == "arm_sdk":
                msg.motor_cmd[ARM_SDK_WEIGHT_SLOT].q = float(self._weight)
            msg.crc = crc_of_c_layout(msg.c_struct())
            hands = {}
            for side, idx in self._hand_idx.items():
                h = new_hand_cmd()
                for k, i in enumerate(idx):
                    g = self._gains[i]
                    h.motor_cmd[k] = MotorCmd_(dex3_mode(k), float(q[i]), 0.0, float(tau[i]), g.kp, g.kd, 0)
                hands[side] = h
            if self.dry_run:
                body = " ".join(f"{CONTROLLED_JOINTS[k]}={q[i]:+.4f}" for k, i in enumerate(self._ctrl))
                fingers = " ".join(f"{side}=[{','.join(f'{q[i]:+.3f}' for i in idx)}]" for side, idx in self._hand_idx.items())
                kind = "STOP " if final else ("BRAKE " if brake else "")
                print(f"dry-run {kind}#{self._seq} {self._cmd_topic} w={self._weight:.2f} {body} | dex3 {fingers}", file=self._dry_out)
            else:
                self._cmd_writer.write(msg)
                for side, w in self._hand_writers.items():
                    w.write(hands[side])
            self.commands_sent += 1
            return True

    # --- the protocol -------------------------------------------------------------------------
    def joint_names(self) -> tuple[str, ...]:
        return self._names

    def hand_joint_names(self, side: str) -> tuple[str, ...]:
        return HAND_ORDER[side]

    def _wait_state(self, timeout_s: float) -> LowState_:
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while self._state is None and self._fault is None:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RobotNotReady(f"no {TOPIC_LOWSTATE} from the robot within {timeout_s:.0f} s (domain {self.domain}, "
                                        f"network {self.network}): is the robot, or `lfo-bt emulate g1 --domain {self.domain}`, running?")
                self._new_state.wait(left)
            self._raise_if_faulted()
            return self._state

    def reset(self, seed: int | None = None, randomize: bool = False) -> WorldState:
        """Connect: wait for state, check the start pose, ramp the arm-SDK weight in.

        A robot cannot be reset: ``seed``/``randomize`` other than None/False are refused."""
        if seed is not None or randomize:
            raise BadInput("reset", "a real robot's world cannot be reset or randomized")
        self._wait_state(self.connect_timeout_s)
        deadline = time.monotonic() + self.connect_timeout_s
        while self.perception.latest() is None:  # guards need the scene from the first tick on
            if time.monotonic() > deadline:
                raise RobotNotReady(f"no scene state from perception source {self.perception.name!r} within "
                                    f"{self.connect_timeout_s:.0f} s")
            time.sleep(0.01)
        self._use_mount(self.perception.latest())
        with self._lock:
            q = self._q.copy()
        start = np.clip(0.0, self.limiter.lower, self.limiter.upper)  # the scenes' start pose
        err = np.abs(q[self._ctrl] - start[self._ctrl])
        k = int(np.argmax(err))
        if err[k] > self.start_tolerance_rad:
            j = CONTROLLED_JOINTS[k]
            raise RobotNotReady(
                f"robot is far from the start pose: {j} is at {q[self._ctrl][k]:+.3f} rad, start {start[self._ctrl][k]:+.3f} rad "
                f"(|error| {err[k]:.3f} > {self.start_tolerance_rad:.3f} rad); bring the arms to the start pose first")
        q[[i for idx in self._hand_idx.values() for i in idx]] = start[[i for idx in self._hand_idx.values() for i in idx]]
        with self._lock:
            self._target = q.copy()
            self._sent = q.copy()
        if self._handle_sigint and self._prev_sigint is None and threading.current_thread() is threading.main_thread():
            self._prev_sigint = signal.signal(signal.SIGINT, self._on_sigint)
        # the weight ramp: hold the measured pose while our share goes 0 -> 1
        self._t0_tick = self._state.tick
        self._due_tick = float(self._state.tick)
        n = max(1, int(round(self.weight_ramp_s * self.control_rate))) if self.mode == "arm_sdk" else 1
        for k in range(1, n + 1):
            self._weight = k / n
            self.advance(1)
        self._weight = 1.0
        self._t0_tick = self._state.tick
        self._world = None
        return self.world()

    def _use_mount(self, scene) -> None:
        """Check the robot's mount against ours and load the kinematics for it (the palms'
        forward kinematics needs the base where it stands)."""
        robot_mount = scene.base.mount if scene.base is not None else "fixed"
        if self.mount == "mobile" and robot_mount != "mobile":
            raise RobotNotReady(f"the robot reports no walking base (perception source {self.perception.name!r}: mount {robot_mount}); "
                                f"run with --mount fixed, or start the emulator with `lfo-bt emulate g1 --mount mobile`")
        if self.mount == "fixed" and scene.base is not None:
            # a robot that can walk, used as if on a stand: plans start from the mount's pose,
            # so it must stand there
            T = self._T_world_mount
            off = np.hypot(scene.base.pose[0] - T[0, 3], scene.base.pose[1] - T[1, 3])
            if off > 0.01:
                raise RobotNotReady(f"--mount fixed, but the robot stands {off:.3f} m from the scene's mount pose; "
                                    f"run with --mount mobile")
        if self.kin is None or self.kin.mount != robot_mount:
            self.kin = load_kinematics(with_collisions=False, mount=robot_mount)
            self.kin.set_T_world_base(self._T_world_mount)

    # --- the base -----------------------------------------------------------------------------
    def _send_loco(self, req: Request_) -> None:
        if self.dry_run:
            print(f"dry-run {TOPIC_LOCO_REQUEST} #{req.header.identity.id} api {req.header.identity.api_id} {req.parameter}",
                  file=self._dry_out)
        else:
            self._loco_writer.write(req)

    def set_base_velocity(self, forward: float, left: float, turn: float) -> None:
        """Walk (see :class:`lfo_bt.backend.MobileBase`): clipped to the walking limits here, sent
        to the locomotion service from the next :meth:`advance` on, rate-limited."""
        if self.loco is None:
            raise TaskFailure("the robot is on a fixed mount: it cannot walk (run with --mount mobile)")
        with self._lock:
            if self._estop is not None or self._fault is not None:
                self.loco.requests_suppressed += 1
                return  # stopped: the base stands
            self.loco.set_velocity(forward, left, turn)

    def _latest_scene(self):
        """The perception source's newest scene state; a message it refuses stops the run."""
        try:
            return self.perception.latest()
        except PerceptionFault as exc:
            self._trip(str(exc))
            return None

    def base_state(self, scene=None) -> BaseState:
        """The base as the perception source reports it (the emulator's ground truth), with
        the command being sent; the mount's pose when the source reports no base."""
        scene = scene if scene is not None else self._latest_scene()
        cmd = self.loco.command.copy() if self.loco is not None else np.zeros(3)
        if scene is not None and scene.base is not None:
            b = scene.base
            return BaseState(self.mount, b.pose.copy(), b.velocity.copy(), cmd, b.height)  # type: ignore[arg-type]
        T = self._T_world_mount
        return BaseState(self.mount, np.array([T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0])]), np.zeros(3), cmd, float(T[2, 3]))  # type: ignore[arg-type]

    def world(self) -> WorldState:
        with self._lock:
            st = self._state
            scene = self._latest_scene()
            key = (st.tick if st else None, scene.tick_ms if scene else None, self.commands_sent, tuple(self._closure.values()),
                   None if self.loco is None else self.loco.requests_sent)
            if self._world is not None and key == self._world_key:
                return self._world
            jp = dict(zip(self._names, self._q.tolist()))
            jv = dict(zip(self._names, self._dq.tolist()))
            targets = dict(zip(self._names, self._target.tolist()))
            tick = st.tick if st else self._t0_tick
        base = self.base_state(scene)
        qk = {n: jp[n] for n in CONTROLLED_JOINTS}
        if self.kin.base_joints:
            qk.update(zip(BASE_JOINTS, base_q_from_world(self._T_world_mount, base.pose).tolist()))
        self.kin.set_q(qk)
        palms = {s: self.kin.T_world_frame(PALM_FRAME[s]) for s in ("right", "left")}
        hands = {}
        if scene is not None:
            from dataclasses import replace

            hands = {s: replace(h, closure=self._closure[s]) for s, h in scene.hands.items()}
        w = WorldState(
            time=(tick - self._t0_tick) / 1000.0,
            joint_positions=jp,
            joint_velocities=jv,
            joint_targets=targets,
            objects=dict(scene.objects) if scene else {},
            articulations=dict(scene.articulations) if scene else {},
            hands=hands,
            palms=palms,
            object_contacts=dict(scene.object_contacts) if scene else {},
            base=base,
        )
        self._world, self._world_key = w, key
        return w

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        with self._lock:
            new = self._target.copy()
            for n, v in targets.items():
                i = self._idx.get(n)
                if i is None:
                    raise KeyError(f"no commandable joint {n!r}; e.g. {', '.join(CONTROLLED_JOINTS[:3])}, ...")
                new[i] = float(v)
            if self._estop is None:
                self._target = self.limiter.clip_position(new)

    def set_hand(self, side: str, closure: float | str) -> None:
        from robots.g1.joints import hand_closure_targets  # the one closure table (robots/g1)

        c = hand_closure(closure)
        self._closure[side] = c
        self.set_joint_targets(hand_closure_targets(side, c))

    def _raise_if_faulted(self) -> None:
        if self._fault is not None:
            raise RobotFault(self._fault)

    def advance(self, n: int = 1) -> None:
        """Send the targets, then let ``n`` control periods of robot time pass."""
        period_ms = 1000.0 / self.control_rate
        for _ in range(int(n)):
            self._raise_if_faulted()
            with self._lock:
                if self._estop is None:  # decided under the lock: an e-stop from the receiver cannot slip in between
                    self._publish(self._target)
                    if self.loco is not None and self._fault is None:
                        self.loco.tick()
                now_tick = self._state.tick
                due = self._due_tick + period_ms
                if now_tick >= due + period_ms:
                    due = float(now_tick)  # late (a long tick): resynchronise, no burst
                self._due_tick = due
                while self._fault is None and self._state.tick < due:
                    self._new_state.wait(0.005)
                if self._state is not None:
                    self._ages_ms.append(self.watch.age_s(time.monotonic()) * 1000.0)
                while self._estop is not None and self._fault is None:
                    self._new_state.wait(0.005)  # braking: the receiver finishes it
            self._raise_if_faulted()
        self._world = None

    def step(self, n: int = 1) -> WorldState:
        self.advance(n)
        return self.world()

    def wait(self, seconds: float) -> WorldState:
        return self.step(max(1, int(round(seconds * self.control_rate))))

    # --- images: a robot has no renderer here --------------------------------------------------
    def render(self, path: str | Path | None = None, camera: str | None = None, width: int = 640, height: int = 480) -> bytes:
        raise BadInput("--video", "the g1-dds backend has no renderer (record the emulator or the robot instead)")

    def start_recording(self, path: str | Path, fps: float = 30.0, camera: str | None = None, width: int = 640, height: int = 480) -> None:
        raise BadInput("--video", "the g1-dds backend cannot record video")

    def stop_recording(self) -> Path | None:
        return None

    # --- the report ---------------------------------------------------------------------------
    def report(self) -> dict[str, Any]:
        """What the run report says about the link and the safety layer."""
        ages = np.asarray(self._ages_ms or [0.0])
        lat = np.asarray(self._latency_ms or [0.0])
        e = self._estop
        return {
            "name": self.name,
            "network": self.network,
            "domain": self.domain,
            "mode": self.mode,
            "command_topic": self._cmd_topic,
            "dry_run": self.dry_run,
            "control_rate_hz": self.control_rate,
            "commands_sent": self.commands_sent,
            "commands_rate_limited": self.rate.refused,
            "commands_suppressed_after_stop": self.commands_suppressed,
            "states_received": self.states_received,
            "states_lost": self.states_lost,
            "state_crc_refused": self.crc_refused,
            "state_age_ms": {"p50": float(np.percentile(ages, 50)), "p99": float(np.percentile(ages, 99)), "max": float(ages.max())},
            "state_latency_ms": {"p50": float(np.percentile(lat, 50)), "p99": float(np.percentile(lat, 99))},
            "receiver": {"held_up": self.watch.held, "max_gap_ms": round(self.watch.max_gap_s * 1000.0, 1),
                         "stale_verdicts_deferred": self.watch.deferred},
            "watchdog_ms": self.watchdog_s * 1000.0,
            "limits": self.limiter.report(),
            "stop": None if self._fault is None else {"reason": self._fault, "last_command_seq": self.stop_seq},
            "estop": None if e is None else {"source": e["source"], "braked_s": e["braked_s"], "brake_commands": e.get("commands", 0),
                                             "brake_command_max_gap_ms": round(1000 * e.get("max_gap_s", 0.0), 1),
                                             "last_moving": e.get("last_moving")},
            "perception": self.perception.name,
            "realtime_priority": self.realtime_priority,
            "gravity_feedforward": self.gravity is not None,
            "mount": self.mount,
            "locomotion": None if self.loco is None else self.loco.report(),
        }

    def close(self) -> None:
        self._running = False
        if self._receiver.is_alive() and threading.current_thread() is not self._receiver:
            self._receiver.join(timeout=1.0)
        if self._prev_switch is not None:
            sys.setswitchinterval(self._prev_switch)
            self._prev_switch = None
        if self._prev_sigint is not None:
            try:
                signal.signal(signal.SIGINT, self._prev_sigint)
            except ValueError:
                pass
            self._prev_sigint = None
        self.perception.close()

    def __enter__(self) -> "G1DdsBackend":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_backend(scene: str = "kitchen", **options: Any) -> G1DdsBackend:
    """Backend factory: ``make_backend("kitchen", network="lo", domain=17)``."""
    return G1DdsBackend(scene, **options)
