"""The demonstration: what a person showed and said, as the encoder sees it.

A demonstration is the verbal and visual input of the paper's encoder (Sec. IV): the
instruction text (optionally with word timestamps from speech recognition), a time series
of human-skeleton poses, optional object tracks from the RGB-D side, the scene it was
recorded in, and the sensor it came from.

Every recording format (Azure Kinect body tracking, Kinect v2 CSV, …) lands here through a
recording-format plugin, which converts units and frames once, so the encoder never meets
a sensor convention:

* positions are in metres in the **world** frame of the scene (the reader applied the
  camera-to-world transform recorded in :class:`SensorInfo`);
* joints carry the **Azure Kinect body-tracking names** (:data:`AZURE_KINECT_JOINTS`), the
  reference skeleton; "left"/"right" are the demonstrator's own;
* time is seconds since the first frame, strictly increasing;
* gaps the reader repaired are listed in ``repairs`` so nothing is silently invented.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from lfo_bt.model.bounds import Number

__all__ = [
    "AZURE_KINECT_JOINTS",
    "BODY_JOINTS",
    "WordStamp",
    "Instruction",
    "SkeletonFrame",
    "ObjectTrack",
    "SensorInfo",
    "Demonstration",
]

#: Strict: a JSON number, never a string or a boolean coerced (lfo_bt.model.bounds).
Finite = Number
Vec3 = tuple[Finite, Finite, Finite]

#: The Azure Kinect body-tracking joint set (k4abt, 32 joints), in SDK index order.
AZURE_KINECT_JOINTS: tuple[str, ...] = (
    "PELVIS", "SPINE_NAVEL", "SPINE_CHEST", "NECK",
    "CLAVICLE_LEFT", "SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT",
    "HAND_LEFT", "HANDTIP_LEFT", "THUMB_LEFT",
    "CLAVICLE_RIGHT", "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT",
    "HAND_RIGHT", "HANDTIP_RIGHT", "THUMB_RIGHT",
    "HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT",
    "HIP_RIGHT", "KNEE_RIGHT", "ANKLE_RIGHT", "FOOT_RIGHT",
    "HEAD", "NOSE", "EYE_LEFT", "EAR_LEFT", "EYE_RIGHT", "EAR_RIGHT",
)

#: Joints the encoder needs in every frame: the body frame (spine, shoulders) and both arms.
#: A recording without them is not a body the encoder can read.
BODY_JOINTS: tuple[str, ...] = (
    "PELVIS", "SPINE_NAVEL", "SPINE_CHEST",
    "SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT",
    "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT",
)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class WordStamp(_Strict):
    """One recognized word and when it was said [s since the first frame]."""

    word: str
    t_start: Finite
    t_end: Finite


class Instruction(_Strict):
    """The verbal input: the transcribed instruction, optionally word-timed."""

    text: str
    words: list[WordStamp] | None = None


class SkeletonFrame(_Strict):
    """One body pose: joint positions [m, world] and tracking confidence in [0, 1]."""

    t: Finite = Field(description="time since the first frame [s]")
    joints: dict[str, Vec3] = Field(description="joint name → position [m, world]")
    confidence: dict[str, Annotated[float, Field(ge=0.0, le=1.0)]] = Field(
        default_factory=dict, description="joint name → confidence (1 tracked, 0.5 inferred/low, 0 repaired)"
    )


class ObjectTrack(_Strict):
    """The RGB-D side: positions of one object (cup, door handle…) over time."""

    name: str = Field(description="object or articulation name, as in the environment model")
    t: list[Finite] = Field(description="sample times [s since the first frame]")
    positions: list[Vec3] = Field(description="positions [m, world]")

    @model_validator(mode="after")
    def _same_length(self) -> ObjectTrack:
        if len(self.t) != len(self.positions):
            raise ValueError(f"track {self.name!r}: {len(self.t)} times but {len(self.positions)} positions")
        return self


class SensorInfo(_Strict):
    """Where the skeleton came from and how it was converted."""

    format: str = Field(description="recording format plugin that read it, e.g. 'azure_kinect'")
    source: str = Field(description="the recording file")
    rate_hz: Finite = Field(gt=0, description="median frame rate [Hz]")
    frame: str = Field(default="world", description="frame of all positions after conversion")
    units: str = Field(default="m", description="units of all positions after conversion")
    native_units: str = Field(description="units in the recording, e.g. 'mm'")
    native_frame: str = Field(description="the sensor's frame convention, in words")
    T_world_camera: list[list[Finite]] = Field(
        description="4×4 homogeneous camera-to-world transform applied to native positions [m]"
    )
    camera_pose_source: str = Field(description="where T_world_camera came from (recording, sidecar, identity)")


class Demonstration(_Strict):
    """A one-shot demonstration: instruction, skeleton frames, object tracks, scene, sensor."""

    schema_version: str = "1.0"
    instruction: Instruction
    scene: str | None = Field(default=None, description="environment model it was recorded in, e.g. 'kitchen'")
    sensor: SensorInfo
    frames: list[SkeletonFrame] = Field(min_length=1)
    objects: list[ObjectTrack] = Field(default_factory=list)
    repairs: list[str] = Field(default_factory=list, description="gaps the reader filled, one line each")

    _cache: dict = PrivateAttr(default_factory=dict)

    @model_validator(mode="after")
    def _ordered(self) -> Demonstration:
        for i in range(1, len(self.frames)):
            if not self.frames[i].t > self.frames[i - 1].t:
                raise ValueError(f"frames[{i}].t = {self.frames[i].t} is not after frames[{i - 1}].t")
        return self

    def times(self) -> np.ndarray:
        """Frame times (T,) [s]."""
        if "t" not in self._cache:
            self._cache["t"] = np.array([f.t for f in self.frames], float)
        return self._cache["t"]

    def joint_names(self) -> list[str]:
        """Joints present in every frame, in reference order."""
        common = set(self.frames[0].joints)
        for f in self.frames[1:]:
            common &= f.joints.keys()
        return [j for j in AZURE_KINECT_JOINTS if j in common]

    def positions(self, joint: str) -> np.ndarray:
        """One joint over time (T, 3) [m, world]."""
        key = ("p", joint)
        if key not in self._cache:
            self._cache[key] = np.array([f.joints[joint] for f in self.frames], float)
        return self._cache[key]

    def joint_array(self, joints: tuple[str, ...] | list[str] | None = None) -> np.ndarray:
        """Several joints over time (T, J, 3) [m, world]; default: all common joints."""
        names = list(joints) if joints is not None else self.joint_names()
        return np.stack([self.positions(j) for j in names], axis=1)

    def track(self, name: str) -> ObjectTrack | None:
        """The object track of ``name``, if the demonstration has one."""
        return next((o for o in self.objects if o.name == name), None)
