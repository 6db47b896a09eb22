"""PC-NC: Force goal: lift the object off its supporting surface along the axis (pick up)."""

from lfo_bt.model.skills import AttachingAxisSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {
    **{v: (("PC-NC", "NC-NC"),) for v in ("take", "remove", "pick", "lift", "raise")},
    **{v: (("PC-NC", "NC-NC", "NC-PC"),) for v in ("move", "bring", "flip", "fold")},
}


class PcNcTask(TaskPlugin):
    spec = TaskSpec(
        type="PC-NC",
        start=ContactState.PC,
        end=ContactState.NC,
        skill_model=AttachingAxisSkill,
        verbs=VERBS,
        control="force",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("free",),
    )


plugin = PcNcTask()
