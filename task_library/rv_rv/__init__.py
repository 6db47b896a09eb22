"""RV-RV: Hybrid: turn about the hinge on the demonstrated arc (radius, angle), pulling toward the rotation centre."""

from lfo_bt.model.skills import ArcSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {}


class RvRvTask(TaskPlugin):
    spec = TaskSpec(
        type="RV-RV",
        start=ContactState.RV,
        end=ContactState.RV,
        skill_model=ArcSkill,
        verbs=VERBS,
        control="hybrid",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("revolute",),
    )


plugin = RvRvTask()
