"""The task-model decoder: a task model becomes one py_trees tree executing on a backend.

Public API: :func:`build_tree`, :func:`execute`, :class:`DecoderContext`, the step types of
:mod:`lfo_bt.decoder.steps` and :class:`TaskBehaviour`, the base of every task plugin's
decoder behaviour.
"""

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.builder import build_tree
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.decoder.execute import Execution, execute, preflight

__all__ = ["TaskBehaviour", "build_tree", "DecoderContext", "Execution", "execute", "preflight"]
