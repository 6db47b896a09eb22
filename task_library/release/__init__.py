"""release: Open the hand and retreat, leaving the object at rest in the release location (Table II)."""

from lfo_bt.model.skills import ReleaseSkill
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {"drop": (("release",),), "fall": (("release",),)}


class ReleaseTask(TaskPlugin):
    spec = TaskSpec(
        type="release",
        start=None,
        end=None,
        skill_model=ReleaseSkill,
        verbs=VERBS,
        control="grasp",
        summary=__doc__.split(": ", 1)[1],
    )


plugin = ReleaseTask()
