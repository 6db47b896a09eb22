"""The verb knowledge base (paper Table III) and the task detector's verbal half.

Verbs are owned by task plugins (``TaskSpec.verbs``), so a new plugin brings its verbs
along; this module only gathers them, finds them in an utterance (with a small
rule-based lemmatizer, so "picked", "opens" and "wiping" match) and serializes their
candidate task sequences in utterance order into GMR sequences (Sec. IV-B).
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.states import GRASP, RELEASE
from lfo_bt.plugins import Registry, get_registry

__all__ = ["VerbMatch", "knowledge_base", "tokenize", "lemmatize", "find_verbs", "merge_sequences", "gmr_sequences",
           "target_kind", "named_target"]

Sequence_ = tuple[str, ...]

# Irregular forms of the knowledge base's verbs (and a few common ones).
_IRREGULAR = {
    "took": "take", "taken": "take", "taking": "take",
    "laid": "lay", "lain": "lay",
    "brought": "bring", "held": "hold", "swept": "sweep", "shook": "shake", "shaken": "shake",
    "fell": "fall", "fallen": "fall", "cutting": "cut", "putting": "put",
    "stirred": "stir", "stirring": "stir", "dipped": "dip", "dipping": "dip", "mopped": "mop",
    "mopping": "mop", "scrubbed": "scrub", "scrubbing": "scrub", "dropped": "drop", "dropping": "drop",
    "plugged": "plug", "plugging": "plug", "rubbed": "rub", "rubbing": "rub", "grabbed": "grab",
    "grabbing": "grab", "flipped": "flip", "flipping": "flip", "chopped": "chop", "chopping": "chop",
    "shut": "shut", "shutting": "shut",
}
_TOKEN = re.compile(r"[A-Za-z]+(?:'[a-z]+)?")


@dataclass(frozen=True)
class VerbMatch:
    """A verb of the knowledge base found in an utterance."""

    word: str  #: as spoken
    lemma: str  #: its base form, the knowledge base's key
    start: int  #: character offset in the utterance
    candidates: tuple[Sequence_, ...]  #: candidate task sequences (Table III)
    owners: tuple[str, ...]  #: the task types whose plugins declared it


def knowledge_base(registry: Registry | None = None) -> dict[str, tuple[tuple[Sequence_, ...], tuple[str, ...]]]:
    """verb → (candidate sequences, owning task types), merged over all task plugins."""
    registry = registry or get_registry()
    kb: dict[str, tuple[list[Sequence_], list[str]]] = {}
    for t, spec in registry.tasks.items():
        for verb, seqs in spec.verbs.items():
            cands, owners = kb.setdefault(verb, ([], []))
            owners.append(t)
            for s in seqs:
                if tuple(s) not in cands:
                    cands.append(tuple(s))
    return {v: (tuple(c), tuple(o)) for v, (c, o) in sorted(kb.items())}


def tokenize(text: str) -> list[tuple[str, int]]:
    """Words and their character offsets."""
    return [(m.group(0), m.start()) for m in _TOKEN.finditer(text)]


def _candidates(word: str) -> list[str]:
    w = word.lower()
    out = [w]
    if w in _IRREGULAR:
        out.insert(0, _IRREGULAR[w])
    for suffix in ("ing", "ed"):
        if w.endswith(suffix) and len(w) > len(suffix) + 2:
            stem = w[: -len(suffix)]
            out += [stem, stem + "e"]
            if len(stem) > 2 and stem[-1] == stem[-2]:
                out.append(stem[:-1])
            if suffix == "ed" and stem.endswith("i"):
                out.append(stem[:-1] + "y")
    if w.endswith("ies") and len(w) > 4:
        out.append(w[:-3] + "y")
    if w.endswith("es") and len(w) > 3:
        out.append(w[:-2])
    if w.endswith("s") and not w.endswith("ss") and len(w) > 3:
        out.append(w[:-1])
    return out


def lemmatize(word: str, vocabulary: set[str] | dict[str, object] | None = None) -> str:
    """Base form of ``word``: the first rule-derived candidate in ``vocabulary`` (the
    knowledge base's verbs by default), else the lower-cased word."""
    vocab = vocabulary if vocabulary is not None else knowledge_base()
    for c in _candidates(word):
        if c in vocab:
            return c
    return word.lower()


def find_verbs(text: str, registry: Registry | None = None) -> list[VerbMatch]:
    """The knowledge-base verbs of ``text``, in utterance order."""
    kb = knowledge_base(registry)
    found = []
    for word, start in tokenize(text):
        lemma = lemmatize(word, kb)
        if lemma in kb:
            cands, owners = kb[lemma]
            found.append(VerbMatch(word, lemma, start, cands, owners))
    return found


def merge_sequences(sequences: list[Sequence_]) -> list[str]:
    """Serialize chosen per-verb sequences into one GMR sequence.

    ``grasp``/``release`` verbs are implied by the frame (every operation has them); where
    one verb's sequence ends with the task the next one starts with (pick → ``…NC-NC`` and
    place → ``NC-NC…``), the shared task is one task, not two.
    """
    tasks: list[str] = []
    for seq in sequences:
        for i, t in enumerate(s for s in seq if s not in (GRASP, RELEASE)):
            if i == 0 and tasks and tasks[-1] == t:
                continue
            tasks.append(t)
    return [GRASP, *tasks, RELEASE]


def _chains(seq: list[str], registry: Registry) -> bool:
    middle = seq[1:-1]
    if not middle:
        return False
    for a, b in zip(middle, middle[1:]):
        if registry.tasks[a].end != registry.tasks[b].start:
            return False
    return True


def target_kind(name: str | None, environment: EnvironmentModel | None) -> str | None:
    """What a named target is, in the terms of ``TaskSpec.applies_to``: ``free`` for an
    object, ``revolute``/``prismatic`` for an articulation; ``None`` when unknown."""
    if name is None or environment is None:
        return None
    for a in environment.articulations:
        if a.name == name:
            return a.kind
    return "free" if any(o.name == name for o in environment.objects) else None


def named_target(text: str, environment: EnvironmentModel | None) -> str | None:
    """The first object or articulation of ``environment`` the utterance names, by its name or
    a word of it ("fridge" or "door" for ``fridge-door``; plurals too); ``None`` if none."""
    if environment is None:
        return None
    words: dict[str, str] = {}
    for thing in [*(a.name for a in environment.articulations), *(o.name for o in environment.objects)]:
        for w in [thing, *thing.split("-")]:
            words.setdefault(w.lower(), thing)
    for word, _ in tokenize(text):
        for c in (word.lower(), word.lower()[:-1] if word.lower().endswith("s") else None):
            if c and c in words:
                return words[c]
    return None


def _applicable(seq: Sequence_, registry: Registry, kind: str | None) -> bool:
    return all(registry.tasks[t].applies(kind) for t in seq if t in registry.tasks)


def gmr_sequences(matches: list[VerbMatch], registry: Registry | None = None, target: str | None = None) -> list[list[str]]:
    """Every GMR sequence the verbs allow (one candidate per verb), keeping those that chain.

    ``target`` is the kind of thing the instruction acts on (:func:`target_kind`): a verb's
    candidates whose tasks cannot act on it are dropped first (``TaskSpec.applies_to``), so a
    plugin's "push" for free objects does not compete with "push the drawer closed".  One
    sequence for "Pick up a red cup and place it on the shelf."; two for "Open it." with no
    known target (prismatic or revolute) — the encoder's trajectory fit picks between them.
    """
    registry = registry or get_registry()
    out: list[list[str]] = []
    per_verb = []
    for m in matches:
        fitting = [c for c in m.candidates if _applicable(c, registry, target)]
        if fitting:  # a verb none of whose tasks can act on the target does not describe it
            per_verb.append(fitting)
    if not per_verb:
        return []
    for combo in itertools.product(*per_verb):
        seq = merge_sequences(list(combo))
        if seq not in out and all(t in registry.tasks for t in seq) and _chains(seq, registry):
            out.append(seq)
    return out
