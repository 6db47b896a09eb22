"""Our own DDS types for the emulator's ground truth (not Unitree's): see :mod:`.perception`."""

# no `from __future__ import annotations`: cyclonedds reads the annotations as objects
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import annotations as annotate
from cyclonedds.idl.types import uint32

__all__ = ["GroundTruth_", "Environment_", "EStop_"]


@dataclass
@annotate.final
class GroundTruth_(IdlStruct, typename="lfo_bt.msg.GroundTruth_"):
    tick: uint32  # [ms] robot clock of the physics state
    payload: str  # JSON, see perception.encode_scene_state
    crc: uint32  # zlib CRC-32 of the UTF-8 payload


@dataclass
@annotate.final
class Environment_(IdlStruct, typename="lfo_bt.msg.Environment_"):
    payload: str  # EnvironmentModel as JSON
    crc: uint32


@dataclass
@annotate.final
class EStop_(IdlStruct, typename="lfo_bt.msg.EStop_"):
    """A soft e-stop request (``lfo-bt estop``) to every g1-dds backend on the domain."""

    reason: str
    crc: uint32  # zlib CRC-32 of the UTF-8 reason
