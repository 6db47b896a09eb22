"""PC-PC: Hybrid: slide along the surface plane on the demonstrated trajectory while pressing with the modelled normal force (wipe)."""

from lfo_bt.model.skills import PlaneSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {v: (("PC-PC",),) for v in ("mop", "burnish", "wipe", "polish", "vacuum", "scratch", "buff", "sweep", "rub", "scrub", "dust", "paint", "scrape")}


class PcPcTask(TaskPlugin):
    spec = TaskSpec(
        type="PC-PC",
        start=ContactState.PC,
        end=ContactState.PC,
        skill_model=PlaneSkill,
        verbs=VERBS,
        control="hybrid",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("free",),
    )


plugin = PcPcTask()
