"""OR-RV: Force goal: pull a hinged part (door) off its closed stop."""

from lfo_bt.model.skills import DetachingAxisSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {v: (("OR-RV", "RV-RV"),) for v in ("pull", "twist", "turn", "plug", "open")}


class OrRvTask(TaskPlugin):
    spec = TaskSpec(
        type="OR-RV",
        start=ContactState.OR,
        end=ContactState.RV,
        skill_model=DetachingAxisSkill,
        verbs=VERBS,
        control="force",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("revolute",),
    )


plugin = OrRvTask()
