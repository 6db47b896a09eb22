"""PR-PR: Hybrid: move along the rail line the demonstrated distance, compliant in the orthogonal plane."""

from lfo_bt.model.skills import LineSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {}


class PrPrTask(TaskPlugin):
    spec = TaskSpec(
        type="PR-PR",
        start=ContactState.PR,
        end=ContactState.PR,
        skill_model=LineSkill,
        verbs=VERBS,
        control="hybrid",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("prismatic",),
    )


plugin = PrPrTask()
