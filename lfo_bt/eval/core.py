"""The core things the evaluator needs that are moving while it is written, imported here and
nowhere else in :mod:`lfo_bt.eval`, so pointing them at their new homes is one edit:

* the synthetic demonstrator (``lfo_bt.encoder.synth`` → ``lfo_bt.synth``);
* the environment model of a scene (``lfo_bt.model.environment`` → ``lfo_bt.scene``).
"""

from __future__ import annotations

try:  # the demonstrator's new home
    from lfo_bt.synth import OPERATIONS, synthesize  # type: ignore[import-not-found]
except ImportError:  # before the move
    from lfo_bt.encoder.synth import OPERATIONS, synthesize  # type: ignore[no-redef]

try:
    from lfo_bt.scene import load_environment  # type: ignore[import-not-found]
except ImportError:
    from lfo_bt.model.environment import load_environment  # type: ignore[no-redef]

__all__ = ["OPERATIONS", "synthesize", "load_environment"]
