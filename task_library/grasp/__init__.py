"""grasp: Close the hand on the target object (Table II); the grasp position is computed on site from the object's pose now."""

from lfo_bt.model.skills import GraspSkill
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {"grab": (("grasp",),)}


class GraspTask(TaskPlugin):
    spec = TaskSpec(
        type="grasp",
        start=None,
        end=None,
        skill_model=GraspSkill,
        verbs=VERBS,
        control="grasp",
        summary=__doc__.split(": ", 1)[1],
    )


plugin = GraspTask()
