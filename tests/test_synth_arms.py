"""The synthetic demonstrator's arms move like a person's (issue 14 item 4): the elbow out while
pulling a handle, the forearm forward while carrying — not hanging at place-low.  Read from the
noise-free skeleton's codes (``truth["postures"]``) over the demonstrated tasks' frames."""

from __future__ import annotations

import pytest

from lfo_bt.scene import load_environment
from lfo_bt.synth import synthesize

ENV = load_environment("kitchen")


def _codes(op: str, seed: int, task: str, segment: str) -> tuple[str, list[str]]:
    """The manipulating hand, and its ``segment``'s clean codes over ``task``'s frames."""
    tr = synthesize(op, ENV, seed=seed, noise="none").truth
    k = tr["sequence"].index(task) - 1  # task_frames bound the tasks between grasp and release
    a, b = tr["task_frames"][k], tr["task_frames"][k + 1]
    return tr["hand"], [f[f"{tr['hand']}_{segment}"] for f in tr["postures"][a:b + 1]]


@pytest.mark.parametrize("op,task", [("open-drawer", "PR-PR"), ("close-drawer", "PR-PR"), ("open-fridge", "RV-RV")])
def test_the_elbow_is_out_while_pulling_a_handle(op, task):
    for seed in (1, 2):
        side, upper = _codes(op, seed, task, "upper_arm")
        out = [c for c in upper if c.startswith(side)]  # right-low, right-forward-low, … for the right arm
        assert len(out) >= 0.6 * len(upper), (op, seed, upper)


def test_the_forearm_is_forward_while_carrying():
    for seed in (1, 2):
        _, fore = _codes("pick-carry-place-cup", seed, "NC-NC", "forearm")
        assert "place-low" not in fore and all("forward" in c for c in fore), fore
