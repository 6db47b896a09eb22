"""Unitree ``unitree_hg`` DDS message types for the G1, written from the public specification.

Why our own: the backend must speak exactly the robot's wire format (type names, field
order, array lengths), but must not depend on Unitree's SDK package.  The field layout
below follows the message definitions published in ``unitreerobotics/unitree_sdk2_python``
(``unitree_hg/msg/dds_``, BSD-3); the code is ours.  Type names are the robot's, so a real
G1 and the emulator see the same topics with the same types.

Topics (:data:`TOPIC_*`):

* ``rt/lowstate`` — :class:`LowState_` from the robot at 500 Hz: 35 motor slots
  (q, dq, ddq, tau_est, ...), the pelvis IMU, a tick [ms] and a CRC.
* ``rt/lowcmd`` — :class:`LowCmd_` to the robot in debug mode (every motor, the robot's own
  locomotion controller off).
* ``rt/arm_sdk`` — :class:`LowCmd_` to the robot while its locomotion controller balances:
  only waist and arm slots (12–28) are read; slot 29's ``q`` is the arm-SDK *weight* in
  [0, 1] that blends our targets with the locomotion controller's (:data:`ARM_SDK_WEIGHT_SLOT`).
* ``rt/dex3/{left,right}/cmd`` / ``.../state`` — :class:`HandCmd_` / :class:`HandState_`,
  7 motors per Dex3 hand (no CRC field in these messages).
"""

# no `from __future__ import annotations`: cyclonedds reads the annotations as objects

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import annotations as annotate
from cyclonedds.idl.types import array, float32, int16, sequence, uint8, uint32

__all__ = [
    "MotorCmd_",
    "MotorState_",
    "IMUState_",
    "LowCmd_",
    "LowState_",
    "PressSensorState_",
    "HandCmd_",
    "HandState_",
    "NUM_MOTOR_SLOTS",
    "ARM_SDK_WEIGHT_SLOT",
    "TOPIC_LOWSTATE",
    "TOPIC_LOWCMD",
    "TOPIC_ARM_SDK",
    "hand_cmd_topic",
    "hand_state_topic",
    "new_low_cmd",
    "new_low_state",
    "new_hand_cmd",
    "new_hand_state",
]

NUM_MOTOR_SLOTS = 35  #: motor slots in LowCmd_/LowState_ (the G1 uses 29; 29 is the arm-SDK weight)
ARM_SDK_WEIGHT_SLOT = 29
NUM_HAND_MOTORS = 7

TOPIC_LOWSTATE = "rt/lowstate"
TOPIC_LOWCMD = "rt/lowcmd"
TOPIC_ARM_SDK = "rt/arm_sdk"


def hand_cmd_topic(side: str) -> str:
    return f"rt/dex3/{side}/cmd"


def hand_state_topic(side: str) -> str:
    return f"rt/dex3/{side}/state"


@dataclass
@annotate.final
@annotate.autoid("sequential")
class MotorCmd_(IdlStruct, typename="unitree_hg.msg.dds_.MotorCmd_"):
    """One motor's command: the robot applies tau = kp·(q − q_m) + kd·(dq − dq_m) + tau."""

    mode: uint8 = 0  # 1 = enabled (servo), 0 = off; Dex3: bit-packed id | status | timeout
    q: float32 = 0.0  # [rad]
    dq: float32 = 0.0  # [rad/s]
    tau: float32 = 0.0  # [N m] feed-forward
    kp: float32 = 0.0  # [N m/rad]
    kd: float32 = 0.0  # [N m s/rad]
    reserve: uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class MotorState_(IdlStruct, typename="unitree_hg.msg.dds_.MotorState_"):
    mode: uint8 = 0
    q: float32 = 0.0  # [rad]
    dq: float32 = 0.0  # [rad/s]
    ddq: float32 = 0.0  # [rad/s^2]
    tau_est: float32 = 0.0  # [N m]
    temperature: array[int16, 2] = field(default_factory=lambda: [0, 0])  # [deg C] surface, winding
    vol: float32 = 0.0  # [V]
    sensor: array[uint32, 2] = field(default_factory=lambda: [0, 0])
    motorstate: uint32 = 0  # error bits
    reserve: array[uint32, 4] = field(default_factory=lambda: [0, 0, 0, 0])


@dataclass
@annotate.final
@annotate.autoid("sequential")
class IMUState_(IdlStruct, typename="unitree_hg.msg.dds_.IMUState_"):
    quaternion: array[float32, 4] = field(default_factory=lambda: [1.0, 0.0, 0.0, 0.0])  # [w, x, y, z]
    gyroscope: array[float32, 3] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [rad/s]
    accelerometer: array[float32, 3] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [m/s^2]
    rpy: array[float32, 3] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [rad]
    temperature: int16 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class LowCmd_(IdlStruct, typename="unitree_hg.msg.dds_.LowCmd_"):
    mode_pr: uint8 = 0  # 0 = ankle pitch/roll (PR) mode
    mode_machine: uint8 = 0  # robot variant; must echo the LowState_'s value
    motor_cmd: array[MotorCmd_, NUM_MOTOR_SLOTS] = field(default_factory=lambda: [MotorCmd_() for _ in range(NUM_MOTOR_SLOTS)])
    reserve: array[uint32, 4] = field(default_factory=lambda: [0, 0, 0, 0])
    crc: uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class LowState_(IdlStruct, typename="unitree_hg.msg.dds_.LowState_"):
    version: array[uint32, 2] = field(default_factory=lambda: [0, 0])
    mode_pr: uint8 = 0
    mode_machine: uint8 = 0
    tick: uint32 = 0  # [ms] robot clock
    imu_state: IMUState_ = field(default_factory=IMUState_)
    motor_state: array[MotorState_, NUM_MOTOR_SLOTS] = field(default_factory=lambda: [MotorState_() for _ in range(NUM_MOTOR_SLOTS)])
    wireless_remote: array[uint8, 40] = field(default_factory=lambda: [0] * 40)
    reserve: array[uint32, 4] = field(default_factory=lambda: [0, 0, 0, 0])
    crc: uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class PressSensorState_(IdlStruct, typename="unitree_hg.msg.dds_.PressSensorState_"):
    pressure: array[float32, 12] = field(default_factory=lambda: [0.0] * 12)
    temperature: array[float32, 12] = field(default_factory=lambda: [0.0] * 12)
    lost: uint32 = 0
    reserve: uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class HandCmd_(IdlStruct, typename="unitree_hg.msg.dds_.HandCmd_"):
    motor_cmd: sequence[MotorCmd_] = field(default_factory=list)
    reserve: array[uint32, 4] = field(default_factory=lambda: [0, 0, 0, 0])


@dataclass
@annotate.final
@annotate.autoid("sequential")
class HandState_(IdlStruct, typename="unitree_hg.msg.dds_.HandState_"):
    motor_state: sequence[MotorState_] = field(default_factory=list)
    press_sensor_state: sequence[PressSensorState_] = field(default_factory=list)
    imu_state: IMUState_ = field(default_factory=IMUState_)
    power_v: float32 = 0.0
    power_a: float32 = 0.0
    system_v: float32 = 0.0
    device_v: float32 = 0.0
    error: array[uint32, 2] = field(default_factory=lambda: [0, 0])
    reserve: array[uint32, 2] = field(default_factory=lambda: [0, 0])


def new_low_cmd() -> LowCmd_:
    return LowCmd_()


def new_low_state() -> LowState_:
    return LowState_()


def new_hand_cmd() -> HandCmd_:
    return HandCmd_(motor_cmd=[MotorCmd_() for _ in range(NUM_HAND_MOTORS)])


def new_hand_state() -> HandState_:
    return HandState_(motor_state=[MotorState_() for _ in range(NUM_HAND_MOTORS)])




# --- fast codecs -----------------------------------------------------------------------------
# cyclonedds' generic serializer takes ~0.4 ms for a LowState_ in Python; at 500 Hz on two
# cores that is a fifth of the budget.  These precompiled ``struct`` layouts write the same
# bytes (XCDR, little-endian; the tests compare them with the generic serializer) in a few
# microseconds.  The C layouts are the ones the CRC is defined on (see :mod:`.crc`): the
# same values, but with C's alignment of nested structs.
import struct as _struct  # noqa: E402

_CDR_LE_HEADERS = (b"\x00\x01\x00\x00", b"\x00\x07\x00\x00")  # XCDR1 / XCDR2, little-endian
_CMD_CDR = _struct.Struct("<BBBx5fI" + "B3x5fI" * (NUM_MOTOR_SLOTS - 1) + "5I")
_CMD_C = _struct.Struct("<BB2xB3x5fI" + "B3x5fI" * (NUM_MOTOR_SLOTS - 1) + "5I")
_STATE_CDR = _struct.Struct("<2IBB2xI13fh" + "Bx4f2hf7I" + "B3x4f2hf7I" * (NUM_MOTOR_SLOTS - 1) + "40B5I")
_STATE_C = _struct.Struct("<2IBB2xI13fh2x" + "B3x4f2hf7I" * NUM_MOTOR_SLOTS + "40B5I")


def _cmd_values(m: LowCmd_) -> list:
    v: list = [m.mode_pr, m.mode_machine]
    for c in m.motor_cmd:
        v += (c.mode, c.q, c.dq, c.tau, c.kp, c.kd, c.reserve)
    v += m.reserve
    v.append(m.crc)
    return v


def _cmd_from_values(v: tuple) -> LowCmd_:
    motors = [MotorCmd_(*v[2 + 7 * i : 9 + 7 * i]) for i in range(NUM_MOTOR_SLOTS)]
    k = 2 + 7 * NUM_MOTOR_SLOTS
    return LowCmd_(v[0], v[1], motors, list(v[k : k + 4]), v[k + 4])


def _state_values(m: LowState_) -> list:
    i = m.imu_state
    v: list = [*m.version, m.mode_pr, m.mode_machine, m.tick, *i.quaternion, *i.gyroscope, *i.accelerometer, *i.rpy, i.temperature]
    for s in m.motor_state:
        v += (s.mode, s.q, s.dq, s.ddq, s.tau_est, *s.temperature, s.vol, *s.sensor, s.motorstate, *s.reserve)
    v += m.wireless_remote
    v += m.reserve
    v.append(m.crc)
    return v


def _state_from_values(v: tuple) -> LowState_:
    imu = IMUState_(list(v[5:9]), list(v[9:12]), list(v[12:15]), list(v[15:18]), v[18])
    motors = []
    for k in range(19, 19 + 15 * NUM_MOTOR_SLOTS, 15):
        motors.append(MotorState_(v[k], v[k + 1], v[k + 2], v[k + 3], v[k + 4], [v[k + 5], v[k + 6]], v[k + 7], [v[k + 8], v[k + 9]], v[k + 10], list(v[k + 11 : k + 15])))
    k = 19 + 15 * NUM_MOTOR_SLOTS
    return LowState_([v[0], v[1]], v[2], v[3], v[4], imu, motors, list(v[k : k + 40]), list(v[k + 40 : k + 44]), v[k + 44])


def _install_fast_codec(cls, cdr: _struct.Struct, c_layout: _struct.Struct, values, from_values) -> None:
    generic_serialize = cls.serialize
    generic_deserialize = cls.deserialize.__func__

    def serialize(self, buffer=None, endianness=None, use_version_2=None) -> bytes:
        if buffer is not None or endianness is not None or use_version_2:
            return generic_serialize(self, buffer=buffer, endianness=endianness, use_version_2=use_version_2)
        return _CDR_LE_HEADERS[0] + cdr.pack(*values(self))

    def deserialize(klass, data: bytes, has_header: bool = True, use_version_2=None):
        data = bytes(data)
        if has_header and data[:4] in _CDR_LE_HEADERS and len(data) >= 4 + cdr.size:
            return from_values(cdr.unpack_from(data, 4))
        return generic_deserialize(klass, data, has_header=has_header, use_version_2=use_version_2)

    def c_struct(self) -> bytes:
        """The message laid out as its C struct (what the CRC is computed on)."""
        return c_layout.pack(*values(self))

    cls.serialize = serialize
    cls.deserialize = classmethod(deserialize)
    cls.c_struct = c_struct


_install_fast_codec(LowCmd_, _CMD_CDR, _CMD_C, _cmd_values, _cmd_from_values)
_install_fast_codec(LowState_, _STATE_CDR, _STATE_C, _state_values, _state_from_values)


# Dex3 messages: sequences, so the layout depends on the element counts (cached per count).
_HAND_CMD_CDR: dict[int, _struct.Struct] = {}
_HAND_STATE_CDR: dict[tuple[int, int], _struct.Struct] = {}


def _hand_cmd_struct(n: int) -> _struct.Struct:
    if n not in _HAND_CMD_CDR:
        _HAND_CMD_CDR[n] = _struct.Struct("<I" + "B3x5fI" * n + "4I")
    return _HAND_CMD_CDR[n]


def _hand_state_struct(n: int, p: int) -> _struct.Struct:
    if (n, p) not in _HAND_STATE_CDR:
        _HAND_STATE_CDR[(n, p)] = _struct.Struct("<I" + "B3x4f2hf7I" * n + "I" + "12f12f2I" * p + "13fh2x4f2I2I")
    return _HAND_STATE_CDR[(n, p)]


def _hand_cmd_serialize(self, buffer=None, endianness=None, use_version_2=None) -> bytes:
    if buffer is not None or endianness is not None or use_version_2:
        return _generic_hand_cmd_serialize(self, buffer=buffer, endianness=endianness, use_version_2=use_version_2)
    v: list = [len(self.motor_cmd)]
    for c in self.motor_cmd:
        v += (c.mode, c.q, c.dq, c.tau, c.kp, c.kd, c.reserve)
    v += self.reserve
    return _CDR_LE_HEADERS[0] + _hand_cmd_struct(len(self.motor_cmd)).pack(*v)


def _hand_cmd_deserialize(klass, data: bytes, has_header: bool = True, use_version_2=None):
    data = bytes(data)
    if has_header and data[:4] in _CDR_LE_HEADERS and len(data) >= 8:
        n = int.from_bytes(data[4:8], "little")
        st = _hand_cmd_struct(n)
        if n <= 64 and len(data) >= 4 + st.size:
            v = st.unpack_from(data, 4)
            motors = [MotorCmd_(*v[1 + 7 * i : 8 + 7 * i]) for i in range(n)]
            return HandCmd_(motors, list(v[1 + 7 * n : 5 + 7 * n]))
    return _generic_hand_cmd_deserialize(klass, data, has_header=has_header, use_version_2=use_version_2)


def _hand_state_serialize(self, buffer=None, endianness=None, use_version_2=None) -> bytes:
    if buffer is not None or endianness is not None or use_version_2:
        return _generic_hand_state_serialize(self, buffer=buffer, endianness=endianness, use_version_2=use_version_2)
    v: list = [len(self.motor_state)]
    for s in self.motor_state:
        v += (s.mode, s.q, s.dq, s.ddq, s.tau_est, *s.temperature, s.vol, *s.sensor, s.motorstate, *s.reserve)
    v.append(len(self.press_sensor_state))
    for p in self.press_sensor_state:
        v += (*p.pressure, *p.temperature, p.lost, p.reserve)
    i = self.imu_state
    v += (*i.quaternion, *i.gyroscope, *i.accelerometer, *i.rpy, i.temperature, self.power_v, self.power_a, self.system_v, self.device_v, *self.error, *self.reserve)
    return _CDR_LE_HEADERS[0] + _hand_state_struct(len(self.motor_state), len(self.press_sensor_state)).pack(*v)


def _hand_state_deserialize(klass, data: bytes, has_header: bool = True, use_version_2=None):
    data = bytes(data)
    if has_header and data[:4] in _CDR_LE_HEADERS and len(data) >= 8:
        n = int.from_bytes(data[4:8], "little")
        at = 8 + 56 * n
        if n <= 64 and len(data) >= at + 4:
            p = int.from_bytes(data[at : at + 4], "little")
            st = _hand_state_struct(n, p)
            if p <= 64 and len(data) >= 4 + st.size:
                v = st.unpack_from(data, 4)
                motors = []
                for k in range(1, 1 + 15 * n, 15):
                    motors.append(MotorState_(v[k], v[k + 1], v[k + 2], v[k + 3], v[k + 4], [v[k + 5], v[k + 6]], v[k + 7], [v[k + 8], v[k + 9]], v[k + 10], list(v[k + 11 : k + 15])))
                k = 2 + 15 * n
                press = []
                for _ in range(p):
                    press.append(PressSensorState_(list(v[k : k + 12]), list(v[k + 12 : k + 24]), v[k + 24], v[k + 25]))
                    k += 26
                imu = IMUState_(list(v[k : k + 4]), list(v[k + 4 : k + 7]), list(v[k + 7 : k + 10]), list(v[k + 10 : k + 13]), v[k + 13])
                k += 14
                return HandState_(motors, press, imu, v[k], v[k + 1], v[k + 2], v[k + 3], [v[k + 4], v[k + 5]], [v[k + 6], v[k + 7]])
    return _generic_hand_state_deserialize(klass, data, has_header=has_header, use_version_2=use_version_2)


_generic_hand_cmd_serialize = HandCmd_.serialize
_generic_hand_cmd_deserialize = HandCmd_.deserialize.__func__
_generic_hand_state_serialize = HandState_.serialize
_generic_hand_state_deserialize = HandState_.deserialize.__func__
HandCmd_.serialize = _hand_cmd_serialize
HandCmd_.deserialize = classmethod(_hand_cmd_deserialize)
HandState_.serialize = _hand_state_serialize
HandState_.deserialize = classmethod(_hand_state_deserialize)
