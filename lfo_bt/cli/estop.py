"""``lfo-bt estop``: a soft e-stop for running hardware backends.

Each backend that supports it registers a sender in the entry-point group ``lfo_bt.estop``
(``g1-dds``: publishes on the DDS domain; every g1-dds backend there brakes within 100 ms, as
on Ctrl-C).  It is software: a robot's own e-stop stays the one to trust.  Example::

    lfo-bt estop --network lo --domain 17 --reason "cup slipping"
"""

from __future__ import annotations

import argparse
import importlib.metadata as md

from lfo_bt.errors import UnknownPlugin

GROUP = "lfo_bt.estop"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("estop", help="soft e-stop for running hardware backends", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--backend", default="g1-dds", help="which backend's e-stop (default: g1-dds)")
    senders = {ep.name: ep for ep in md.entry_points(group=GROUP)}
    added: set[str] = set()
    for ep in senders.values():  # each sender adds its own options (network, domain, ...)
        try:
            cli = ep.load()
        except Exception:
            continue
        before = {a.dest for a in p._actions}
        group = p.add_argument_group(ep.name)
        for action in _options(cli):
            if action["dest"] not in before | added:
                group.add_argument(*action["flags"], **action["kw"])
                added.add(action["dest"])
    p.set_defaults(func=lambda args: _run(args, senders))


def _options(cli) -> list[dict]:
    """The options ``cli.add_arguments`` would add, replayed onto our parser."""
    probe = argparse.ArgumentParser(add_help=False)
    cli.add_arguments(probe)
    out = []
    for a in probe._actions:
        kw = {"help": a.help, "default": a.default, "dest": a.dest}
        if a.type is not None:
            kw["type"] = a.type
        if a.metavar is not None:
            kw["metavar"] = a.metavar
        out.append({"dest": a.dest, "flags": a.option_strings, "kw": kw})
    return out


def _run(args: argparse.Namespace, senders: dict[str, md.EntryPoint]) -> int:
    if args.backend not in senders:
        raise UnknownPlugin("e-stop backend", args.backend, list(senders))
    return int(senders[args.backend].load().run(args) or 0)
