"""What an evaluation runs: trials, each a task model on one randomized scene.

Seeds are derived, never drawn: every demonstration seed and scene seed is a pure function
of ``--seed`` and the trial's place (its group's name, demonstration index, trial index),
through NumPy's ``SeedSequence``.  The same ``--seed`` therefore gives the same trials in
any order, on any number of workers, and a resumed run recognises its own trials by id.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

__all__ = ["DemoSpec", "TrialSpec", "derive_seed", "model_trials", "one_shot_demos", "one_shot_trials", "parse_seed_list"]

_DEMO, _SCENE = 1, 2  # the purpose of a derived seed


def derive_seed(root: int, group: str, demo: int, trial: int, purpose: int) -> int:
    """A 31-bit seed from ``root`` and a trial's place; independent streams per purpose."""
    words = [int(root) & 0xFFFFFFFF, (int(root) >> 32) & 0xFFFFFFFF, zlib.crc32(group.encode()), demo, trial, purpose]
    return int(np.random.SeedSequence(words).generate_state(1, np.uint32)[0] >> 1)


@dataclass(frozen=True)
class DemoSpec:
    """One synthetic demonstration of ``operation`` to encode (one-shot mode)."""

    group: str
    operation: str
    demo: int
    demo_seed: int
    scene: str = "kitchen"
    #: the scene seed of this demonstration's trial 0 (trial t: this + t) when the seeds are
    #: given (``--demo-seeds``: the issue's protocol, synth seed S run with ``--seed S+1``);
    #: None: derived from the root seed
    first_scene_seed: int | None = None

    @property
    def id(self) -> str:
        return f"{self.group}/d{self.demo:02d}"


@dataclass(frozen=True)
class TrialSpec:
    """One run of a task model on the scene randomized by ``scene_seed``.

    ``model_text`` is the task model's JSON (sent to the worker, so a cluster needs no shared
    files); ``criterion`` is what the trial is judged by (:mod:`lfo_bt.eval.criteria`)."""

    group: str
    trial: int
    scene_seed: int
    model: str  #: the model's file (a path as given, or under --out/models/)
    model_text: str = field(repr=False, compare=False)
    criterion: dict[str, Any] = field(default_factory=dict, compare=False)
    demo: int | None = None
    demo_seed: int | None = None
    scene: str = "kitchen"
    max_time_s: float = 120.0

    @property
    def id(self) -> str:
        return f"{self.group}/d{self.demo:02d}/t{self.trial}" if self.demo is not None else f"{self.group}/t{self.trial}"

    def public(self) -> dict[str, Any]:
        """The spec as a trial record shows it (without the model's text)."""
        d = asdict(self)
        d.pop("model_text")
        return {"id": self.id, **d}


def model_trials(models: list[tuple[str, str, str, dict[str, Any]]], trials: int, seed: int, scene: str,
                 max_time_s: float) -> list[TrialSpec]:
    """``trials`` trials of each ``(group, path, json_text, criterion)``."""
    return [
        TrialSpec(group=g, trial=t, scene_seed=derive_seed(seed, g, 0, t, _SCENE), model=path, model_text=text,
                  criterion=crit, scene=scene, max_time_s=max_time_s)
        for g, path, text, crit in models
        for t in range(trials)
    ]


def one_shot_demos(operations: list[str], demos: int, seed: int, scene: str, demo_seeds: list[int] | None = None) -> list[DemoSpec]:
    """``demos`` demonstrations of each operation, each with its own derived seed; or, with
    ``demo_seeds``, one per listed synth seed S, whose trials run on scenes S+1, S+2, …
    (what ``lfo-bt synth OP --seed S`` → ``encode`` → ``run --randomize --seed S+1`` does)."""
    if demo_seeds is not None:
        return [DemoSpec(op, op, d, int(s), scene, first_scene_seed=int(s) + 1) for op in operations for d, s in enumerate(demo_seeds)]
    return [DemoSpec(op, op, d, derive_seed(seed, op, d, 0, _DEMO), scene) for op in operations for d in range(demos)]


def parse_seed_list(text: str) -> list[int]:
    """``"1000-1099"``, ``"3,7,9"`` or a mix (``"1-3,10"``) as a list of seeds, in order,
    without repeats; raises ValueError saying what is wrong."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        a, sep, b = part.partition("-")
        try:
            lo, hi = (int(a), int(b)) if sep else (int(part), int(part))
        except ValueError:
            raise ValueError(f"{part!r} is not a seed or a range A-B of seeds") from None
        if lo < 0 or hi < lo:
            raise ValueError(f"{part!r}: seeds are ≥ 0 and a range A-B has A ≤ B")
        out.extend(k for k in range(lo, hi + 1) if k not in out)
    if not out:
        raise ValueError("no seeds given")
    return out


def one_shot_trials(demo: DemoSpec, model_path: str, model_text: str, criterion: dict[str, Any], trials: int, seed: int,
                    max_time_s: float) -> list[TrialSpec]:
    """The ``trials`` runs of one encoded demonstration, on scenes it was not shown."""
    def scene_seed(t: int) -> int:
        return demo.first_scene_seed + t if demo.first_scene_seed is not None else derive_seed(seed, demo.group, demo.demo, t, _SCENE)

    return [
        TrialSpec(group=demo.group, trial=t, scene_seed=scene_seed(t), model=model_path,
                  model_text=model_text, criterion=criterion, demo=demo.demo, demo_seed=demo.demo_seed, scene=demo.scene,
                  max_time_s=max_time_s)
        for t in range(trials)
    ]
