"""PR-OP: Force goal: push a sliding part onto its closed stop until the force rises."""

from lfo_bt.model.skills import AttachingAxisSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

# 'close' and 'shut' are not in Table III (which has only 'cover'); they are added so
# that "Close the fridge." encodes.  The 51 verbs of the table are all kept.

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {"cover": (("PR-PR", "PR-OP"),), "close": (("PR-PR", "PR-OP"),), "shut": (("PR-PR", "PR-OP"),)}


class PrOpTask(TaskPlugin):
    spec = TaskSpec(
        type="PR-OP",
        start=ContactState.PR,
        end=ContactState.OP,
        skill_model=AttachingAxisSkill,
        verbs=VERBS,
        control="force",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("prismatic",),
    )


plugin = PrOpTask()
