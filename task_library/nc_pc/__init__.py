"""NC-PC: Force goal: bring the held object down onto a surface until the modelled contact force is felt (place)."""

from lfo_bt.model.skills import DetachingAxisSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {v: (("NC-NC", "NC-PC"),) for v in ("put", "click", "lay", "restore", "weigh", "chop", "place", "slice", "cut", "press")}


class NcPcTask(TaskPlugin):
    spec = TaskSpec(
        type="NC-PC",
        start=ContactState.NC,
        end=ContactState.PC,
        skill_model=DetachingAxisSkill,
        verbs=VERBS,
        control="force",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("free",),
    )


plugin = NcPcTask()
