"""Robot-side retargeting of the person's codes (issue 14 item 2).

* The demonstrator's arms map onto the robot's by the hand that manipulated: a left-handed
  demonstration's left-arm codes are the robot's left arm's posture target (and the report
  scores the left arm); when the scene makes the robot use the other hand than the person
  did, that arm takes the person's manipulating arm's codes mirrored (left ↔ right).
* The 26 directions mean the same to both bodies: they are defined in the body frame the paper
  builds from spine and shoulders, and the robot's torso frame (where the IK's posture tasks and
  the posture watch read the robot's arm) *is* that frame when built from the robot's own pelvis
  and shoulders.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.encoder.binding import Binding, bind_hand
from lfo_bt.model.posture import body_frame
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.motion.kinematics import BODY_FRAME, SEGMENT_POINT_FRAMES, load_kinematics
from lfo_bt.scene import load_environment

from conftest import EXAMPLES

MODEL = EXAMPLES / "pick-carry-place-cup.json"


def _pairs(doc, side: str) -> set[tuple[str, str]]:
    return {(f.code(f"{side}_upper_arm").value, f.code(f"{side}_forearm").value)
            for op in doc.operations for t in op.tasks if t.posture for f in t.posture.frames}


# A left-handed demonstration drives the robot's left arm: tests/test_posture_display.py
# (test_a_left_handed_demonstration_drives_the_robots_left_arm), on its fake-backend run.


def test_the_other_hand_takes_the_manipulating_arms_codes_mirrored():
    doc = load_task_model(MODEL)
    env = load_environment("kitchen")
    # as if the person had carried the cup in the right hand: swap the arms, mirrored
    from lfo_bt.encoder.binding import _mirrored_posture

    op = doc.operations[0]
    op.tasks[0] = op.tasks[0].model_copy(update={"skill": op.tasks[0].skill.model_copy(update={"hand": "right"})})
    op.tasks[:] = [t.model_copy(update={"posture": _mirrored_posture(t.posture)}) for t in op.tasks]
    shown = _pairs(doc, "right")
    notes = bind_hand(doc, env, Binding(target="cup", destination="shelf-top"))
    assert doc.operations[0].tasks[0].skill.hand == "left" and "postures mirrored" in notes[0]
    mirror = {"left": "right", "right": "left"}
    flip = lambda c: "-".join(mirror.get(w, w) for w in c.split("-"))  # noqa: E731
    assert _pairs(doc, "left") == {(flip(u), flip(f)) for u, f in shown}


def test_the_robots_torso_frame_is_the_papers_body_frame():
    """Built from the robot's own pelvis and shoulders as the encoder builds the person's, the
    body frame lies within 1° of the torso link's axes the robot's codes are read
    in — so a code means the same direction relative to either trunk."""
    kin = load_kinematics(with_collisions=False)
    for q in ({}, {"waist_yaw_joint": 0.4}):
        kin.set_q({n: q.get(n, 0.0) for n in kin_names(kin)})
        R_torso = kin.T_world_frame(BODY_FRAME)[:3, :3]
        sh = {s: kin.T_world_frame(SEGMENT_POINT_FRAMES[s][0])[:3, 3] for s in ("left", "right")}
        pelvis = kin.T_world_frame("pelvis")[:3, 3]
        # as lfo_bt.encoder.posture.body_axes builds the person's: left along the shoulder line,
        # up perpendicular to it in the plane that holds the spine point (here the pelvis)
        mid, across = (sh["left"] + sh["right"]) / 2, (sh["left"] - sh["right"]) / np.linalg.norm(sh["left"] - sh["right"])
        down = pelvis - mid
        R_paper = body_frame(mid + down - (down @ across) * across, mid, sh["left"], sh["right"])
        angle = math.degrees(math.acos(np.clip((np.trace(R_torso.T @ R_paper) - 1) / 2, -1, 1)))
        assert angle < 1.0, (q, angle)  # measured: 0.001°


def kin_names(kin) -> list[str]:
    from lfo_bt.motion.kinematics import CONTROLLED_JOINTS

    return list(CONTROLLED_JOINTS)
