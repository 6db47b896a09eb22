"""The task detector (paper Sec. IV-B): verbs in utterance order, disambiguated by the hand.

The instruction's verbs, looked up in the knowledge base (Table III, owned by the task
plugins, :mod:`lfo_bt.verbs`), give one or more candidate GMR sequences.  Each candidate
is laid over the manipulation — the frames between the grasp pause and the release pause —
and every task plugin of the candidate scores its own segment (``fit``); the candidate
with the best total wins ("open": does the hand slide along a line or swing on an arc?).

How a candidate is laid over the manipulation follows the tasks' control class
(Sec. III-C): a force-goal task that *opens* a sequence (PC-NC, OP-PR, OR-RV) covers the hand's first
:data:`TRANSITION_M`, one that *closes* it (NC-PC, PR-OP, RV-OR) the last
(:func:`transition_cuts`); the position or hybrid task in between gets the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo_bt.encoder.grasp import GraspEvents
from lfo_bt.encoder.segment import EncoderContext, Segment
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import Demonstration
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.states import GRASP, RELEASE
from lfo_bt.plugins import Registry
from lfo_bt.verbs import VerbMatch, find_verbs, gmr_sequences, target_kind, tokenize
from lfo_bt.tasks import TRANSITION_TRAVEL_M

__all__ = ["TaskDetector", "DetectedTasks", "TRANSITION_M", "layout_segments", "transition_cuts", "transition_length",
           "trim_open_end"]

#: Words that are never the verb of an instruction, skipped when naming the unknown one.
_FUNCTION_WORDS = frozenset(
    "please now then first next just and or the a an it this that these those to on in into onto of at from "
    "with by for up down like so i you we me us let lets let's can could would will shall should must".split()
)
#: Hand travel a contact transition (detach / attach) takes at most [m] …
TRANSITION_M = TRANSITION_TRAVEL_M  # shared with the decoder (lfo_bt.tasks)
#: … and at most this fraction of the whole manipulation path.
TRANSITION_FRACTION = 0.25


@dataclass(frozen=True)
class DetectedTasks:
    verbs: list[VerbMatch]
    candidates: list[list[str]]
    scores: list[float]  #: fit total per candidate
    sequence: list[str]  #: the chosen GMR sequence, grasp … release
    segments: list[Segment]  #: one per task of ``sequence``


def transition_cuts(p: np.ndarray) -> tuple[int, int]:
    """Where a detaching transition ends and an attaching one begins, in a manipulation path.

    ``p`` (N, 3) [m] runs from the end of the grasp pause to the start of the release
    pause.  The head ends at the first frame the hand is :func:`transition_length` from
    where it started, the tail begins at the last frame it is that far from where it
    stops.  Straight-line distances, not arc length: tracker jitter inflates arc length on
    slow motions, never a distance between two points.  Returns indices into ``p``.
    """
    trans = transition_length(p)
    d0 = np.linalg.norm(p - p[0], axis=1)
    d1 = np.linalg.norm(p - p[-1], axis=1)
    far0 = np.flatnonzero(d0 >= trans)
    far1 = np.flatnonzero(d1 >= trans)
    a = int(far0[0]) if far0.size else 1
    b = int(far1[-1]) if far1.size else len(p) - 2
    return a, max(b, a + 1)


def transition_length(p: np.ndarray) -> float:
    """Hand travel of a contact transition [m]: :data:`TRANSITION_M`, or a quarter of a short stroke."""
    return min(TRANSITION_M, TRANSITION_FRACTION * max(float(np.linalg.norm(p[-1] - p[0])), 0.01))


def layout_segments(sequence: list[str], events: GraspEvents, registry: Registry) -> list[Segment]:
    """Frames of every task of ``sequence`` (grasp and release included)."""
    hand = events.hand
    m0, m1 = events.grasp_pause[1], events.release_pause[0]
    if m1 <= m0 + 2:
        raise BadInput("encoder", "the hand does not move between the grasp and the release")
    middle = sequence[1:-1]
    ca, cb = transition_cuts(hand.p[m0:m1 + 1])
    head = len(middle) > 1 and registry.task(middle[0]).control == "force"
    tail = len(middle) > 1 and registry.task(middle[-1]).control == "force"
    cut_a = m0 + ca if head else m0
    cut_b = m0 + cb if tail else m1
    cut_b = max(cut_b, cut_a + 1)
    bounds: list[tuple[int, int, str]] = []
    body = [t for i, t in enumerate(middle) if not ((i == 0 and head) or (i == len(middle) - 1 and tail))]
    if head:
        bounds.append((m0, cut_a, "head"))
    if body:
        edges = np.linspace(cut_a, cut_b, len(body) + 1).round().astype(int)
        for k in range(len(body)):
            bounds.append((int(edges[k]), int(edges[k + 1]), "body"))
    if tail:
        bounds.append((cut_b, m1, "tail"))
    segs = [Segment(GRASP, 0, "grasp", 0, events.grasp_frame, hand)]
    for i, (t, (a, b, role)) in enumerate(zip(middle, bounds), start=1):
        segs.append(Segment(t, i, role, a, b, hand))
    segs.append(Segment(RELEASE, len(sequence) - 1, "release", events.release_frame, len(hand.t) - 1, hand))
    return segs


def trim_open_end(sequence: list[str], events: GraspEvents, registry: Registry) -> list[str]:
    """A sequence cut off by the end of the clip keeps only what the clip shows.

    When the clip ends while the object is held (the release is inferred at the last frame),
    a closing position task (a carry, NC-NC) after a detaching transition is dropped if the
    hand travels less than 2 × :data:`TRANSITION_M` after the last pause — the clip shows the
    object lifted off, not carried ("…and pick it up again", then the recording stops).
    """
    middle = sequence[1:-1]
    if len(middle) < 2 or registry.task(middle[-1]).control != "position" or \
            registry.task(middle[-2]).control != "force":
        return sequence
    p = events.hand.p
    speed = events.hand.speed
    slow = np.flatnonzero(speed[:len(p) - 1] < 0.10)
    last_rest = int(slow[-1]) if slow.size else events.grasp_pause[1]
    last_rest = max(last_rest, events.grasp_pause[1])
    travel = float(np.max(np.linalg.norm(p[last_rest:] - p[last_rest], axis=1))) if last_rest < len(p) else 0.0
    if travel < 2 * TRANSITION_M:
        return [sequence[0], *middle[:-1], sequence[-1]]
    return sequence


class TaskDetector:
    """Verbs → candidate sequences → the one the hand trajectory fits best."""

    def __init__(self, registry: Registry, environment: EnvironmentModel | None = None):
        self.registry = registry
        self.environment = environment  #: tells what the target is (a free object, a door, a drawer)

    def verbs(self, demo: Demonstration) -> list[VerbMatch]:
        text = demo.instruction.text
        found = find_verbs(text, self.registry)
        if not found:
            words = [w for w, _ in tokenize(text)]
            if not words:
                raise BadInput(demo.sensor.source, [("lfo_bt.instruction", "no instruction: say what you do "
                                                     "(lfo-bt encode --instruction \"Open the fridge.\")")])
            content = [w.lower() for w in words if w.lower() not in _FUNCTION_WORDS] or [words[0].lower()]
            raise BadInput(demo.sensor.source, [("lfo_bt.instruction", f"{text!r}: no known verb — "
                                                 f"{content[0]!r} is unknown (the verb knowledge base, Table III: "
                                                 "lfo-bt verbs)")])
        return found

    def detect(self, demo: Demonstration, events: GraspEvents, make_context, open_end: bool = False) -> DetectedTasks:
        """``make_context(sequence, segments)`` builds the :class:`EncoderContext` for fits;
        ``open_end``: the clip ended while the object was held (see :func:`trim_open_end`)."""
        verbs = self.verbs(demo)
        kind = "free" if events.target.kind == "object" else target_kind(events.target.name, self.environment)
        candidates = gmr_sequences(verbs, self.registry, target=kind)
        if open_end:
            trimmed: list[list[str]] = []
            for c in candidates:
                c = trim_open_end(c, events, self.registry)
                if c not in trimmed:
                    trimmed.append(c)
            candidates = trimmed
        if not candidates:
            said = ", ".join(f"{v.lemma}: {' or '.join('-'.join(c) for c in v.candidates)}" for v in verbs)
            raise BadInput(demo.sensor.source, [("lfo_bt.instruction", f"the verbs do not chain into one grasp-"
                                                 f"manipulation-release operation ({said})")])
        scores: list[float] = []
        laid: list[list[Segment]] = []
        for seq in candidates:
            segs = layout_segments(seq, events, self.registry)
            ctx: EncoderContext = make_context(seq, segs)
            total = 0.0
            for seg in segs[1:-1]:  # every candidate is scored, on the one scale (lfo_bt.skills.encoding.fit_score)
                score = self.registry.pm.hook.lfo_bt_fit_score(task_type=seg.task_type, segment=seg, context=ctx)
                total += float(score) if score is not None else 0.0
            scores.append(total)
            laid.append(segs)
        best = int(np.argmax(scores))
        return DetectedTasks(verbs, candidates, scores, candidates[best], laid[best])
