"""``lfo-bt eval``: success rates at scale, on Ray.

:func:`evaluate` plans trials with seeds derived from one ``--seed`` (:mod:`.specs`), runs them
on a pool of Ray actors that keep MuJoCo, placo and the models loaded (:mod:`.engine`,
:mod:`.worker`), judges each from the reported world state (:mod:`.criteria`), and writes
``trials.jsonl``, ``summary.json``/``.csv`` and PNGs atomically (:mod:`.output`,
:mod:`.plots`), with Wilson intervals and a failure histogram (:mod:`.stats`, :mod:`.display`).
"""

from lfo_bt.eval.criteria import Verdict, criterion_for_model, infer_criterion, judge
from lfo_bt.eval.evaluate import EvalConfig, EvalResult, evaluate, plan
from lfo_bt.eval.specs import DemoSpec, TrialSpec, derive_seed
from lfo_bt.eval.stats import wilson

__all__ = ["EvalConfig", "EvalResult", "evaluate", "plan", "TrialSpec", "DemoSpec", "derive_seed", "wilson",
           "Verdict", "judge", "infer_criterion", "criterion_for_model"]
