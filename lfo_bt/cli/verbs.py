"""``lfo-bt verbs TEXT``: the knowledge-base verbs of an instruction, in utterance order,
their candidate task sequences (Table III), and the GMR sequences they merge into."""

from __future__ import annotations

import argparse

from lfo_bt.errors import BadInput
from lfo_bt.scene import load_environment
from lfo_bt.verbs import find_verbs, gmr_sequences, named_target, target_kind, tokenize


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("verbs", help="find task verbs in an instruction", description=__doc__)
    p.add_argument("text", nargs="+", help="the instruction, e.g. 'Pick up a red cup and place it on the shelf.'")
    p.add_argument("--scene", default="kitchen", help="scene whose objects and articulations the instruction may name "
                   "(default: kitchen); 'none' for no scene")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    text = " ".join(args.text)
    matches = find_verbs(text)
    if not matches:
        words = [w for w, _ in tokenize(text)]
        hint = f" (is {words[0]!r} a verb? it is not in the knowledge base)" if words else ""
        raise BadInput("instruction", f"no known verb in {text!r}{hint}")
    for m in matches:
        cands = " or ".join("-".join(_states(s)) for s in m.candidates)
        print(f"{m.word!r} ({m.lemma}) at {m.start}: {cands}")
    env = None if args.scene == "none" else load_environment(args.scene)
    target = named_target(text, env)
    kind = target_kind(target, env)
    if target is not None:
        print(f"target: {target} ({kind})")
    seqs = gmr_sequences(matches, target=kind)
    if not seqs:
        raise BadInput("instruction", "the verbs' task sequences do not chain into one GMR operation"
                       + (f" on {target} ({kind})" if target else ""))
    for s in seqs:
        print("GMR:", ", ".join(s))
    return 0


def _states(seq: tuple[str, ...]) -> list[str]:
    """("PC-NC", "NC-NC") → ["PC", "NC", "NC"], the paper's PC-NC-NC notation."""
    if any("-" not in t for t in seq):
        return list(seq)
    out = [seq[0].split("-")[0]]
    for t in seq:
        out.append(t.split("-")[1])
    return out
