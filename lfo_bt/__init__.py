"""lfo-bt: one-shot robot teaching by Learning-from-Observation, executed as behaviour trees.

The core knows no concrete task, backend or recording format; those are plugins found
through the entry-point group ``lfo_bt`` (see :mod:`lfo_bt.hookspecs`).
"""

import pluggy

__version__ = "0.1.0"

#: Marker for plugin implementations: ``@hookimpl def lfo_bt_register_tasks(register): ...``
hookimpl = pluggy.HookimplMarker("lfo_bt")

__all__ = ["__version__", "hookimpl"]
