"""grasp: Close the hand on the target object (Table II); the grasp position is computed on site from the object's pose now."""

from lfo_bt.model.skills import GraspSkill
from lfo_bt.tasks import TaskPlugin, TaskSpec

SUMMARY = __doc__.split(": ", 1)[1]  #: the one-line summary listings show

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {"grab": (("grasp",),)}


class GraspTask(TaskPlugin):
    """Reach and close (:func:`lfo_bt.skills.reach_and_grasp`) so that a resting object stays
    where it is: a cup is reached with its centre where the closed hand holds it; a flat
    object is approached from above beside it, the last leg aimed with the measured hand, and
    the hand advances along the fingers while they close.  How far the grasp moved the object
    is in ``notes["grasp"]`` and the postcondition's reason (target ≤ 1 cm for a resting free
    object, measured by ``benchmarks/bench_release.py``)."""

    spec = TaskSpec(
        type="grasp",
        start=None,
        end=None,
        skill_model=GraspSkill,
        verbs=VERBS,
        control="grasp",
        summary=SUMMARY,
    )


plugin = GraspTask()
