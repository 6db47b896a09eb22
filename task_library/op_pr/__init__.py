"""OP-PR: Force goal: pull a sliding part (drawer) off its closed stop along the rail."""

from lfo_bt.model.skills import DetachingAxisSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {v: (("OP-PR", "PR-PR"),) for v in ("pull", "twist", "turn", "plug", "open")}


class OpPrTask(TaskPlugin):
    spec = TaskSpec(
        type="OP-PR",
        start=ContactState.OP,
        end=ContactState.PR,
        skill_model=DetachingAxisSkill,
        verbs=VERBS,
        control="force",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("prismatic",),
    )


plugin = OpPrTask()
