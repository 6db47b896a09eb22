"""The skill-parameter finder (paper Sec. IV-C): one daemon per detected task.

For every task of the chosen sequence it invokes that task plugin's encoder daemon
(``TaskPlugin.encode``, i.e. ``task_library/<task>/daemon.py``) on the task's segment, and
attaches the demonstrated arm posture of the segment's frames (Sec. III-B).  It knows no
task type itself: a third-party task plugin is encoded exactly like a built-in one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel

from lfo_bt.encoder.posture import PostureEncoder
from lfo_bt.errors import BadInput
from lfo_bt.encoder.segment import EncoderContext, Segment
from lfo_bt.model.posture import PostureSequence
from lfo_bt.plugins import Registry

__all__ = ["FoundTask", "SkillParameterFinder"]


@dataclass(frozen=True)
class FoundTask:
    segment: Segment
    skill: BaseModel
    posture: PostureSequence


class SkillParameterFinder:
    """Runs each task's daemon and cuts the posture sequence to its frames."""

    def __init__(self, registry: Registry, posture: PostureEncoder | None = None):
        self.registry = registry
        self.posture = posture or PostureEncoder()

    def find(self, segments: list[Segment], ctx: EncoderContext, codes: np.ndarray | None = None) -> list[FoundTask]:
        """``codes``: precomputed (T, 4) posture codes of the whole demonstration, if any."""
        if codes is None:
            codes = self.posture.codes(ctx.demo)
        out = []
        for seg in segments:
            skill = self.registry.pm.hook.lfo_bt_encode_skill(task_type=seg.task_type, segment=seg, context=ctx)
            if skill is None:
                raise BadInput(ctx.demo.sensor.source, f"no installed plugin encodes {seg.task_type!r} (an encoder daemon)")
            posture = PostureEncoder.sequence(ctx.demo, codes, seg.start, seg.stop + 1)
            out.append(FoundTask(seg, skill, posture))
        return out
