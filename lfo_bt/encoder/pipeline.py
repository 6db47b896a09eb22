"""The task-model encoder (paper Fig. 4): demonstration in, validated task-model document out.

Three modules in a row — :class:`~lfo_bt.encoder.grasp.GraspDetector` (verbal focus of
attention + hand kinematics → target, hand, grasp and release frames),
:class:`~lfo_bt.encoder.tasks.TaskDetector` (verbs → candidate sequences → the best fit),
:class:`~lfo_bt.encoder.skills.SkillParameterFinder` (one daemon per task) — then the
document is assembled and checked with the same validator ``lfo-bt validate`` uses.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

from lfo_bt import __version__
from lfo_bt.encoder.grasp import GraspDetector, GraspEvents
from lfo_bt.encoder.posture import PostureEncoder
from lfo_bt.encoder.segment import EncoderContext, Segment
from lfo_bt.encoder.skills import FoundTask, SkillParameterFinder
from lfo_bt.encoder.tasks import DetectedTasks, TaskDetector
from lfo_bt.model.demonstration import Demonstration
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.taskmodel import TaskModelDocument, validate_document
from lfo_bt.plugins import Registry, get_registry

__all__ = ["ENCODER_NAME", "Encoding", "encode_demonstration"]

ENCODER_NAME = f"lfo-bt encoder {__version__}"


@dataclass(frozen=True)
class Encoding:
    """The document and what led to it, for the CLI summary and the benchmark."""

    document: TaskModelDocument
    events: GraspEvents
    detected: DetectedTasks
    tasks: list[FoundTask]
    context: EncoderContext


def encode_demonstration(demo: Demonstration, environment: EnvironmentModel | None,
                         registry: Registry | None = None, source: str | None = None,
                         posture: PostureEncoder | None = None, grasp_detector=None,
                         notes: list[str] | None = None, open_end: bool = False) -> Encoding:
    """Encode one demonstration into a validated task-model document (one GMR operation).

    ``grasp_detector`` (anything with ``detect(demo) -> GraspEvents``) replaces the 3-D
    distance detector — a video reader brings one that looks at contact in the image;
    ``notes`` go into ``provenance.notes``; ``open_end`` says the clip ended while the object
    was held (the release is inferred at the last frame): a trailing carry the clip never
    shows is then not part of the operation (:func:`~lfo_bt.encoder.tasks.trim_open_end`).
    """
    registry = registry or get_registry()
    posture = posture or PostureEncoder()
    detector = TaskDetector(registry, environment)
    detector.verbs(demo)  # an instruction without a known verb is refused before any geometry
    events = (grasp_detector or GraspDetector(environment)).detect(demo)

    def context(seq: list[str], segs: list[Segment]) -> EncoderContext:
        return EncoderContext(
            demo=demo, environment=environment, target=events.target, hand=events.hand,
            grasp_frame=events.grasp_frame, release_frame=events.release_frame,
            manipulation=(events.grasp_pause[1], events.release_pause[0]), sequence=tuple(seq),
        )

    detected = detector.detect(demo, events, context, open_end=open_end)
    ctx = context(detected.sequence, detected.segments)
    codes = posture.codes(demo)
    found = SkillParameterFinder(registry, posture).find(detected.segments, ctx, codes)
    if any(not registry.task(f.segment.task_type).prehensile for f in found[1:-1]):
        # a non-prehensile operation (an open-hand push) has no grasp and no release: the
        # detector's grasp and release pauses only bound the contact
        found = found[1:-1]
    verbs = " ".join(v.lemma for v in detected.verbs)
    data = {
        "schema_version": "1.0",
        "instruction": demo.instruction.text,
        "scene": environment.scene if environment is not None else demo.scene,
        "provenance": {
            "source": source or demo.sensor.source,
            "encoder": ENCODER_NAME,
            "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "notes": "; ".join([f"verbs: {verbs}; hand: {events.hand.hand}; target: {events.target.name}; "
                                f"grasp frame {events.grasp_frame}, release frame {events.release_frame}",
                                *(notes or [])]),
        },
        "operations": [{
            "name": f"{verbs} {events.target.name}",
            "tasks": [
                {
                    "type": f.segment.task_type,
                    "skill": f.skill.model_dump(mode="json"),
                    "posture": f.posture.model_dump(mode="json"),
                    "t_start": f.segment.t_start,
                    "t_end": f.segment.t_end,
                }
                for f in found
            ],
        }],
    }
    doc = validate_document(data, source or demo.sensor.source, registry)
    return Encoding(doc, events, detected, found, ctx)
