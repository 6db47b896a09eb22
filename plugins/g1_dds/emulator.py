"""A G1 emulator: a MuJoCo scene that speaks the robot's side of the ``unitree_hg`` protocol.

``lfo-bt emulate g1 --scene kitchen --network lo --domain N`` runs it as its own process, the
way Unitree's ``unitree_mujoco`` bridge is run next to a client.  It reuses the MuJoCo
backend (scene, contacts, the world queries) and changes one thing: the actuators stop being
MuJoCo position servos and become the robot's motor law, driven by the commands it receives:

    tau = clip(kp·(q* − q) + kd·(dq* − dq) + tau_ff, −tau_max, tau_max)

written into each actuator's affine bias (``gain 0, bias = [kp·q* + kd·dq* + tau_ff, −kp,
−kd]``), so MuJoCo's implicit integrator still treats the damping implicitly and the torque
clip is the actuator's force range.

What it listens to and publishes (topics in :mod:`.idl`):

* ``--mode locomotion`` (default, the robot's normal state): ``rt/arm_sdk`` commands waist and
  arms (slots 12–28), blended with the locomotion controller's own arm targets by the weight
  in slot 29's ``q``: q* = w·q_sdk + (1−w)·q_loco, and likewise kp, kd, dq, tau.  The emulated
  locomotion controller holds the arms at the start pose with the scene's gains; legs are not
  simulated (the pelvis is fixed), their slots report zeros.
* ``--mode debug`` (the robot in debug mode, its controller off): ``rt/lowcmd`` commands every
  slot; a motor whose ``mode`` is 0 is limp (no torque).
* ``rt/dex3/{left,right}/cmd``: the hands' 7 motors; a motor whose status bits are 0 is limp.
* Every LowCmd_ is CRC-checked; a mismatch is refused (not applied, counted).
* ``--mount mobile``: the robot stands on the MuJoCo mobile mount's planar base, and the
  emulated locomotion service answers ``SetVelocity`` requests on ``rt/api/sport/request``
  (:mod:`.loco`): each is checked, answered with a ``Response_`` on ``rt/api/sport/response``,
  and drives the base (clipped and ramped by the same walking limits as ``lfo-bt run --mount
  mobile`` in MuJoCo) until its duration runs out; the default, as for ``lfo-bt run``.
  ``--mount fixed``: the pelvis on a stand, no locomotion service.
* ``rt/lowstate`` at 500 Hz (CRC set), ``rt/dex3/*/state`` at 100 Hz, the ground truth
  (:mod:`.perception`) at 125 Hz, the environment model latched.

Emulator-only diagnostics ride in ``LowState_.reserve`` (unused on the robot): ``reserve[0]``
is the sequence number (``LowCmd_.reserve[0]``) of the last command applied, ``reserve[1]``
the number of commands refused for a bad CRC, ``reserve[2]`` physics overruns (steps that
started late by more than one period), ``reserve[3]`` how long the last applied command took
from being written to being applied [µs] (transport plus the wait for the next physics step;
meaningful on one machine, where both clocks are the same).

The physics runs in real time: the emulator's clock is the robot's, ``LowState_.tick`` [ms].
Before any command arrives the robot holds its start pose.  Gravity (``--gravity physics``,
the default): the robot's bodies feel their weight, as a real G1's do, so a client must send
gravity feed-forward (the g1-dds backend does); the emulated firmware compensates gravity for
its own share of each joint (the locomotion controller's 1 − w, an uncommanded hand).
``--gravity compensated`` keeps the MuJoCo scene's gravity compensation instead.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import signal
import sys
import time
from collections.abc import Sequence

import numpy as np

from plugins.g1_dds.crc import crc_of_c_layout
from plugins.g1_dds.idl import (
    ARM_SDK_WEIGHT_SLOT,
    HandCmd_,
    HandState_,
    LowCmd_,
    LowState_,
    TOPIC_ARM_SDK,
    TOPIC_LOWCMD,
    TOPIC_LOWSTATE,
    MotorState_,
    hand_cmd_topic,
    hand_state_topic,
    new_hand_state,
    new_low_state,
)
from plugins.g1_dds.joints import HAND_ORDER, SLOT_OF
from plugins.g1_dds.perception import TOPIC_ENVIRONMENT, TOPIC_GROUND_TRUTH, encode_environment, encode_scene_state
from plugins.g1_dds.idl_truth import Environment_, GroundTruth_
from plugins.g1_dds.idl_api import TOPIC_LOCO_REQUEST, TOPIC_LOCO_RESPONSE, Request_, Response_
from plugins.g1_dds.loco import LocoService
from plugins.g1_dds.transport import LATCHED_QOS, RPC_QOS, DdsLink, wait_until

__all__ = ["G1Emulator", "main", "ARM_SDK_SLOTS", "MODE_MACHINE"]

log = logging.getLogger("lfo_bt.g1_dds.emulator")

ARM_SDK_SLOTS = tuple(range(12, 29))  #: slots the arm-SDK topic commands (waist + arms)
MODE_MACHINE = 5  #: the emulated robot's variant code (a client echoes it back)


def _cmd_arrays(n: int) -> dict[str, np.ndarray]:
    return {k: np.zeros(n) for k in ("q", "dq", "tau", "kp", "kd")}


class G1Emulator:
    """The robot side: one MuJoCo scene, the motor law, the DDS topics."""

    def __init__(self, scene: str = "kitchen", network: str = "lo", domain: int = 0, seed: int | None = None,
                 randomize: bool = False, mode: str = "locomotion", state_rate_hz: float = 500.0,
                 truth_rate_hz: float = 125.0, hand_rate_hz: float = 100.0, gravity: str = "physics", mount: str = "fixed"):
        from plugins.mujoco_backend import MujocoBackend

        if mode not in ("locomotion", "debug"):
            raise ValueError(f"mode must be 'locomotion' or 'debug', not {mode!r}")
        if gravity not in ("physics", "compensated"):
            raise ValueError(f"gravity must be 'physics' or 'compensated', not {gravity!r}")
        self.gravity = gravity
        self.mode = mode
        self.dt = 1.0 / state_rate_hz
        self.sim = MujocoBackend(scene, seed=seed, randomize=randomize, timestep=self.dt, control_rate=state_rate_hz, mount=mount,
                                 visuals=False)  # the robot renders nothing
        self.mount = self.sim.mount
        m = self.sim.model
        self._truth_every = max(1, round(state_rate_hz / truth_rate_hz))
        self._hand_every = max(1, round(state_rate_hz / hand_rate_hz))
        # actuators by joint, and the scene's own servo (the locomotion controller's hold)
        names = self.sim.joint_names()
        self.joints = names
        self._act = np.array([m.actuator(self._actuator_of(j)).id for j in names])
        self._qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in names])
        self._vadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in names])
        self.home_q = np.array([float(self.sim.data.ctrl[a]) for a in self._act])
        self.home_kp = m.actuator_gainprm[self._act, 0].copy()
        self.home_kd = -m.actuator_biasprm[self._act, 2].copy()
        self._index = {j: i for i, j in enumerate(names)}
        self._body = [(SLOT_OF[j], self._index[j]) for j in names if j in SLOT_OF]
        self._hand = {s: [self._index[j] for j in HAND_ORDER[s]] for s in ("left", "right")}
        # motor-law targets, per joint (start: hold the start pose)
        self.cmd = {"q": self.home_q.copy(), "dq": np.zeros(len(names)), "tau": np.zeros(len(names)), "kp": self.home_kp.copy(), "kd": self.home_kd.copy()}
        m.actuator_gainprm[self._act, 0] = 0.0
        m.actuator_ctrllimited[self._act] = 0
        # who holds each joint against gravity: the emulated robot firmware (its locomotion
        # controller for waist and arms, the hand's for fingers) until a client commands it
        self.own_share = np.ones(len(names))
        if gravity == "physics":
            m.body_gravcomp[:] = 0.0  # the robot feels its weight, as a real one does
        self._apply()
        self.link = DdsLink(network, domain)
        self._cmd_reader = self.link.reader(TOPIC_ARM_SDK if mode == "locomotion" else TOPIC_LOWCMD, LowCmd_)
        self._hand_readers = {s: self.link.reader(hand_cmd_topic(s), HandCmd_) for s in ("left", "right")}
        self._state_writer = self.link.writer(TOPIC_LOWSTATE, LowState_)
        self._hand_writers = {s: self.link.writer(hand_state_topic(s), HandState_) for s in ("left", "right")}
        self._truth_writer = self.link.writer(TOPIC_GROUND_TRUTH, GroundTruth_)
        self._env_writer = self.link.writer(TOPIC_ENVIRONMENT, Environment_, qos=LATCHED_QOS)
        self._env_writer.write(encode_environment(self.sim.environment))
        self.loco: LocoService | None = None
        if self.mount == "mobile":  # the locomotion service: base velocity requests
            self._loco_reader = self.link.reader(TOPIC_LOCO_REQUEST, Request_, qos=RPC_QOS)
            self._loco_writer = self.link.writer(TOPIC_LOCO_RESPONSE, Response_, qos=RPC_QOS)
            self.loco = LocoService(lambda v: self.sim.set_base_velocity(*v), self._loco_writer.write)
        self.state = new_low_state()
        self.state.mode_machine = MODE_MACHINE
        self.state.imu_state.accelerometer = [0.0, 0.0, 9.81]
        for s in self.state.motor_state:
            s.temperature = [30, 30]
            s.vol = 24.0
        self.hand_state = {s: new_hand_state() for s in ("left", "right")}
        self.steps = 0
        self.last_seq = 0
        self.last_cmd_delay_us = 0  # written to applied, of the last command [µs] (same clock on loopback)
        self.refused_crc = 0
        self.applied = 0
        self.overruns = 0
        self.late_starts = 0  #: steps that started more than 0.1 ms after they were due
        self.longest_step_s = 0.0
        self.longest_silence_s = 0.0  #: the longest wall-clock gap between two rt/lowstate writes in the loop
        self._last_write_s: float | None = None
        self._stop = False

    @staticmethod
    def _actuator_of(joint: str) -> str:
        return joint.replace("_joint", "")

    # --- commands ---------------------------------------------------------------------------
    def _apply(self) -> None:
        """Write the motor law into the actuators' affine bias (read by every physics step).
        With real gravity, the robot's own controllers add gravity compensation for their
        share of each joint (MuJoCo's bias force at the current state)."""
        m, c = self.sim.model, self.cmd
        tau = c["tau"]
        if self.gravity == "physics":
            tau = tau + self.own_share * self.sim.data.qfrc_bias[self._vadr]
        m.actuator_biasprm[self._act, 0] = c["kp"] * c["q"] + c["kd"] * c["dq"] + tau
        m.actuator_biasprm[self._act, 1] = -c["kp"]
        m.actuator_biasprm[self._act, 2] = -c["kd"]

    def _take_commands(self) -> bool:
        changed = False
        for msg in self._cmd_reader.take(64):
            if crc_of_c_layout(msg.c_struct()) != msg.crc:
                self.refused_crc += 1
                log.warning("LowCmd_ with a bad CRC refused (%d so far)", self.refused_crc)
                continue
            self._apply_body(msg)
            self.last_seq = int(msg.reserve[0])
            self.last_cmd_delay_us = max(0, int((time.time() - msg.sample_info.source_timestamp * 1e-9) * 1e6))
            self.applied += 1
            changed = True
        for side, reader in self._hand_readers.items():
            for msg in reader.take(16):
                self._apply_hand(side, msg)
                changed = True
        if self.loco is not None:
            now = float(self.sim.data.time)
            for msg in self._loco_reader.take(16):
                if isinstance(msg, Request_):
                    self.loco.handle(msg, now)
            self.loco.expire(now)
        return changed

    def _apply_body(self, msg: LowCmd_) -> None:
        c = self.cmd
        if self.mode == "locomotion":
            w = min(max(float(msg.motor_cmd[ARM_SDK_WEIGHT_SLOT].q), 0.0), 1.0) if math.isfinite(msg.motor_cmd[ARM_SDK_WEIGHT_SLOT].q) else 0.0
            for slot, i in self._body:
                if slot not in ARM_SDK_SLOTS:
                    continue
                mc = msg.motor_cmd[slot]
                c["q"][i] = w * mc.q + (1 - w) * self.home_q[i]
                c["dq"][i] = w * mc.dq
                c["tau"][i] = w * mc.tau
                c["kp"][i] = w * mc.kp + (1 - w) * self.home_kp[i]
                c["kd"][i] = w * mc.kd + (1 - w) * self.home_kd[i]
                self.own_share[i] = 1 - w
        else:
            for slot, i in self._body:
                mc = msg.motor_cmd[slot]
                on = mc.mode != 0
                c["q"][i], c["dq"][i] = mc.q, mc.dq
                c["tau"][i] = mc.tau if on else 0.0
                c["kp"][i] = mc.kp if on else 0.0
                c["kd"][i] = mc.kd if on else 0.0
                self.own_share[i] = 0.0
        self._finite_or_limp()

    def _apply_hand(self, side: str, msg: HandCmd_) -> None:
        c = self.cmd
        for k, i in enumerate(self._hand[side]):
            if k >= len(msg.motor_cmd):
                break
            mc = msg.motor_cmd[k]
            on = (mc.mode >> 4) & 0x07 != 0
            c["q"][i], c["dq"][i] = mc.q, mc.dq
            c["tau"][i] = mc.tau if on else 0.0
            c["kp"][i] = mc.kp if on else 0.0
            c["kd"][i] = mc.kd if on else 0.0
            self.own_share[i] = 0.0
        self._finite_or_limp()

    def _finite_or_limp(self) -> None:
        """A motor given NaN or inf does what a real driver does with garbage: nothing."""
        c = self.cmd
        bad = ~(np.isfinite(c["q"]) & np.isfinite(c["dq"]) & np.isfinite(c["tau"]) & np.isfinite(c["kp"]) & np.isfinite(c["kd"]))
        if bad.any():
            for k in c:
                c[k][bad] = 0.0

    # --- state ------------------------------------------------------------------------------
    def tick_ms(self) -> int:
        return int(round(self.sim.data.time * 1000.0))

    def _publish_state(self) -> None:
        d = self.sim.data
        q, dq, ddq = d.qpos[self._qadr], d.qvel[self._vadr], d.qacc[self._vadr]
        tau = d.actuator_force[self._act]
        st = self.state
        ms = st.motor_state
        for slot, i in self._body:
            s: MotorState_ = ms[slot]
            s.mode, s.q, s.dq, s.ddq, s.tau_est = 1, float(q[i]), float(dq[i]), float(ddq[i]), float(tau[i])
        st.tick = self.tick_ms() & 0xFFFFFFFF
        st.reserve = [self.last_seq & 0xFFFFFFFF, self.refused_crc & 0xFFFFFFFF, self.overruns & 0xFFFFFFFF, self.last_cmd_delay_us & 0xFFFFFFFF]
        st.crc = crc_of_c_layout(st.c_struct())
        self._state_writer.write(st)
        now = time.perf_counter()
        if self._last_write_s is not None:  # a robot that went silent: what a client's watchdog would see
            self.longest_silence_s = max(self.longest_silence_s, now - self._last_write_s)
        self._last_write_s = now
        if self.steps % self._hand_every == 0:
            for side, idx in self._hand.items():
                hs = self.hand_state[side]
                for k, i in enumerate(idx):
                    s = hs.motor_state[k]
                    s.mode, s.q, s.dq, s.tau_est = 1, float(q[i]), float(dq[i]), float(tau[i])
                self._hand_writers[side].write(hs)
        if self.steps % self._truth_every == 0:
            self._truth_writer.write(encode_scene_state(self.sim.world(), self.tick_ms()))

    # --- the loop -----------------------------------------------------------------------------
    def step(self) -> None:
        t = time.perf_counter()
        if self._take_commands() or self.gravity == "physics":  # gravity compensation follows the pose
            self._apply()
        self.sim.advance(1)
        self.steps += 1
        self._publish_state()
        self.longest_step_s = max(self.longest_step_s, time.perf_counter() - t)

    def run(self, duration_s: float | None = None, ready: callable = None) -> None:
        """Step in real time until stopped (SIGINT/SIGTERM) or ``duration_s`` of robot time.

        The wait for each step sleeps until ``SPIN_S`` before it is due and spins the rest
        (:func:`.transport.wait_until`):
        a sleeping thread wakes 0.05–0.3 ms late on a virtual machine, and a step that starts
        late delays every command waiting for it.  Objects built before the loop are frozen
        out of the garbage collector (``gc.freeze``), so its collections scan only what the
        loop allocates and stay far below a step.
        """
        import gc

        self._publish_state()
        gc.collect()
        gc.freeze()
        if ready is not None:
            ready()
        self._last_write_s = None  # the silence counts from the loop's first state on
        nxt = time.perf_counter()
        t_end = None if duration_s is None else self.sim.data.time + duration_s
        while not self._stop and (t_end is None or self.sim.data.time < t_end):
            late_s = time.perf_counter() - nxt
            if late_s > 1e-4:
                self.late_starts += 1
            self.step()
            nxt += self.dt
            pause = nxt - time.perf_counter()
            if pause > 0:
                wait_until(nxt)
            elif pause < -self.dt:
                self.overruns += 1
                time.sleep(0.0002)  # at real-time priority a late loop must still yield the core
                nxt = time.perf_counter()  # late: do not burst to catch up

    def stop(self, *_: object) -> None:
        self._stop = True

    def close(self) -> None:
        self.sim.close()


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lfo-bt emulate g1", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return p


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", default="kitchen", help="scene to emulate (default: kitchen)")
    p.add_argument("--network", default="lo", help="network interface to serve on (default: lo)")
    p.add_argument("--domain", type=int, default=0, help="DDS domain id (default 0, the robot's)")
    p.add_argument("--seed", type=int, default=None, help="seed of the scene's randomization")
    p.add_argument("--randomize", nargs="?", const=True, default=False, metavar="VARIATION",
                   help="randomize the scene for --seed: the mount's variation, or the one named (kitchen: `kitchen`, `stand`)")
    p.add_argument("--mode", choices=["locomotion", "debug"], default="locomotion",
                   help="locomotion: obey rt/arm_sdk (default); debug: obey rt/lowcmd")
    p.add_argument("--gravity", choices=["physics", "compensated"], default="physics",
                   help="physics (default): the robot feels its weight, a client sends gravity feed-forward as on a real "
                        "G1; compensated: MuJoCo's gravity compensation on the robot, as in the MuJoCo backend")
    p.add_argument("--mount", choices=["mobile", "fixed"], default="mobile",
                   help="mobile (default, as `lfo-bt run`): the pelvis on the planar walking base, driven by the locomotion "
                        "service's velocity requests (rt/api/sport/request); fixed: on a stand, no locomotion service")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="stop after S seconds of robot time")
    p.add_argument("--priority", type=int, default=0, metavar="N",
                   help="run at real-time (round-robin) priority N, 1-99 (needs root; else warns and runs normally): "
                        "the robot's controller has a real-time computer of its own, the emulator shares one with the client")


def run_from_args(args: argparse.Namespace) -> int:
    from lfo_bt.errors import BadInput
    from plugins.g1_dds.transport import interface_exists

    if not interface_exists(args.network):
        raise BadInput("--network", f"no network interface {args.network!r} on this machine")
    if not (0 <= args.domain <= 232):
        raise BadInput("--domain", f"{args.domain} is outside 0..232")
    if args.priority:
        if not (1 <= args.priority <= 99):
            raise BadInput("--priority", f"{args.priority} is outside 1..99")
        try:  # before DDS starts: Cyclone's own threads inherit the policy
            os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(args.priority))
        except (PermissionError, AttributeError, OSError) as exc:
            print(f"warning: --priority {args.priority}: {exc}; running at normal priority", file=sys.stderr)
    emu = G1Emulator(args.scene, args.network, args.domain, args.seed, args.randomize, args.mode, gravity=args.gravity, mount=args.mount)
    signal.signal(signal.SIGINT, emu.stop)
    signal.signal(signal.SIGTERM, emu.stop)

    def ready() -> None:
        print(f"g1 emulator ready: scene {args.scene}, network {args.network}, domain {args.domain}, mode {args.mode}, mount {emu.mount}, "
              f"{1 / emu.dt:.0f} Hz", flush=True)

    try:
        emu.run(args.duration, ready)
    finally:
        print(f"g1 emulator stopped at t={emu.sim.data.time:.3f} s: {emu.applied} commands applied, "
              f"{emu.refused_crc} refused (CRC), {emu.overruns} overruns, {emu.late_starts} steps started > 0.1 ms late, longest step {emu.longest_step_s * 1000:.1f} ms, "
              f"longest silence {emu.longest_silence_s * 1000:.1f} ms"
              + ("" if emu.loco is None else f"; locomotion: {emu.loco.accepted} velocity requests accepted, {emu.loco.refused} refused, "
                                             f"{emu.loco.expired} ran out"), flush=True)
        emu.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return run_from_args(build_parser().parse_args(argv))




class _Cli:
    """What ``lfo-bt emulate g1`` finds through the ``lfo_bt.emulators`` entry point."""

    help = "the Unitree G1 with Dex3 hands, on unitree_hg DDS topics (MuJoCo, real time)"
    add_arguments = staticmethod(add_arguments)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        import os

        os.environ.setdefault("MUJOCO_GL", "egl")
        return run_from_args(args)


cli = _Cli()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
