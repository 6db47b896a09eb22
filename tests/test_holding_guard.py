"""The holding guard requires opposition: the thumb presses the object against a finger or the
palm, each side above MIN_GRIP_N.  A cup lying in an open hand is not held; and the grip
figure is the squeeze (thumb against fingers and palm), not the sum of every contact."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from lfo_bt.backend import HandContact
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.decoder.guards import MIN_GRIP_N, opposition

CUP_WEIGHT_N = 0.15 * 9.81


def hand(thumb: float = 0.0, fingers: float = 0.0, palm: float = 0.0, body: str = "cup") -> HandContact:
    parts = {"thumb": thumb, "fingers": fingers, "palm": palm}
    touching = {k for k, v in parts.items() if v > 0}
    return HandContact(
        side="left", force=thumb + fingers + palm, bodies=frozenset([body] if touching else []),
        force_by_body={body: thumb + fingers + palm} if touching else {},
        thumb_bodies=frozenset([body] if thumb > 0 else []), finger_bodies=frozenset([body] if fingers > 0 else []),
        closure=0.0 if fingers == 0 else 1.0,
        thumb_force_by_body={body: thumb} if thumb > 0 else {},
        finger_force_by_body={body: fingers} if fingers > 0 else {},
        palm_force_by_body={body: palm} if palm > 0 else {},
    )


def holding(h: HandContact, obj: str = "cup", articulation: bool = False):
    """The decoder's own holding check (DecoderContext.holding) on a world with hand ``h``."""
    world = SimpleNamespace(hands={"left": h})
    ctx = SimpleNamespace(world=lambda: world, body_of=lambda name: name, is_articulation=lambda name: articulation)
    return DecoderContext.holding(ctx, "left", obj)


# a cup lying in an open hand: on the palm with its weight, perhaps leaning on the thumb
OPEN_HAND = {
    "on the palm": dict(palm=CUP_WEIGHT_N),
    "on the palm, leaning on the thumb": dict(palm=0.9 * CUP_WEIGHT_N, thumb=0.3 * CUP_WEIGHT_N),
    "on the fingers, leaning on the thumb": dict(fingers=CUP_WEIGHT_N, thumb=0.5),
}


@pytest.mark.parametrize("case", list(OPEN_HAND))
def test_a_cup_lying_in_an_open_hand_is_not_held(case):
    check = holding(hand(**OPEN_HAND[case]))
    assert not check.ok, check
    assert "not held" in check.reason and f"> {MIN_GRIP_N:g} N" in check.reason


@pytest.mark.parametrize("parts", [dict(thumb=64.0, fingers=54.0, palm=40.0),  # the cup, as measured
                                   dict(thumb=30.0, palm=30.0),  # thumb against the palm alone
                                   dict(thumb=5.0, fingers=5.0)])
def test_thumb_against_a_finger_or_the_palm_holds(parts):
    check = holding(hand(**parts))
    assert check.ok, check
    squeeze = min(parts["thumb"], parts.get("fingers", 0.0) + parts.get("palm", 0.0))
    assert f"squeezed {squeeze:.1f} N" in check.reason


def test_a_handle_only_touched_is_not_held():
    """Any touch of a door used to count; a palm pushing on the handle is not a grasp."""
    assert not holding(hand(palm=12.0, body="fridge-door"), "fridge-door", articulation=True).ok
    assert holding(hand(thumb=27.0, fingers=31.0, palm=61.0, body="fridge-door"), "fridge-door", articulation=True).ok


def test_nothing_in_hand():
    check = holding(hand())
    assert not check.ok and "not in the left hand" in check.reason


def test_squeeze_is_the_opposing_force_not_the_sum():
    h = hand(thumb=64.0, fingers=54.0, palm=40.0)
    assert h.force_by_body["cup"] == pytest.approx(158.0)  # what the grip figure used to say
    assert h.squeeze_N("cup") == pytest.approx(64.0)  # the thumb against fingers and palm
    assert hand(palm=CUP_WEIGHT_N).squeeze_N("cup") == 0.0
    assert opposition(h, "cup").ok


@pytest.mark.sim
def test_mujoco_splits_hand_forces_by_part_and_a_real_grasp_is_held():
    """In MuJoCo, after the grasp of the cup example: thumb and fingers+palm each press with
    tens of newtons, the guard holds, and the grasp's figure is the squeeze."""
    from conftest import EXAMPLES
    from lfo_bt.decoder import execute
    from lfo_bt.model.taskmodel import validate_document
    from lfo_bt.plugins import get_registry

    data = json.loads((EXAMPLES / "pick-carry-place-cup.json").read_text())
    tasks = data["operations"][0]["tasks"]
    tasks[-1]["skill"]["location"] = "table-top"
    data["operations"][0]["tasks"] = [tasks[0], tasks[1], tasks[3], tasks[4]]  # grasp, lift, put down, release
    doc = validate_document(data)
    b = get_registry().backend("mujoco")("kitchen", seed=2, randomize=True)
    seen = []
    ex = execute(doc, b, display="quiet",
                 on_cycle=lambda ctx: seen.append(ctx.world().hands["left"]) if ctx.held["left"] == "cup" else None)
    b.close()
    assert ex.result.outcome == "success", ex.result.reason
    lifted = seen[len(seen) // 2]
    assert lifted.thumb_force_by_body["cup"] > 10 * MIN_GRIP_N
    assert lifted.finger_force_by_body["cup"] + lifted.palm_force_by_body["cup"] > 10 * MIN_GRIP_N
    assert sum(lifted.thumb_force_by_body.values()) + sum(lifted.finger_force_by_body.values()) + sum(
        lifted.palm_force_by_body.values()) == pytest.approx(lifted.force, rel=1e-6)
    grasped = next(t for t in ex.report["transitions"] if t["node"] == "grasp" and t["new"] == "SUCCESS")
    assert "squeeze" in grasped["feedback"] and "thumb against fingers and palm" in grasped["feedback"]
