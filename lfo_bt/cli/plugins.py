"""``lfo-bt plugins``: installed plugins — task types with their states and verbs, backends,
recording formats, the distributions they come from, and any that failed to load."""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from lfo_bt.plugins import get_registry
from lfo_bt.tasks import TaskPlugin


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plugins", help="list installed plugins", description=__doc__)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    reg = get_registry()
    console = Console(soft_wrap=True)
    tasks = Table(title="task types", show_lines=False)
    for col in ("type", "states", "control", "skill model", "daemon", "behaviour", "verbs"):
        tasks.add_column(col)
    for t, spec in reg.tasks.items():
        plugin = reg.plugin(t)
        states = f"{spec.start.value}→{spec.end.value}" if spec.start else "hand"
        if isinstance(plugin, TaskPlugin):
            impl = plugin.implemented()
            daemon, behaviour = ("yes" if impl["daemon"] else "no"), ("yes" if impl["behaviour"] else "no")
        else:  # a plugin implementing the hooks itself: what it answers is known only when asked
            daemon = behaviour = "hooks"
        tasks.add_row(t, states, spec.control, spec.skill_model.__name__, daemon, behaviour, ", ".join(spec.verbs) or "-")
    console.print(tasks)
    console.print(f"backends: {', '.join(reg.backends) or 'none'}")
    console.print(f"scenes: {', '.join(sorted(reg.scenes)) or 'none'}")
    console.print(f"recording formats: {', '.join(reg.recording_formats) or 'none'}")
    dists = Table(title="plugins (entry-point group lfo_bt)")
    for col in ("name", "distribution", "version", "hooks"):
        dists.add_column(col)
    for info in reg.plugins:
        dists.add_row(info.name, info.distribution, info.version, ", ".join(h.removeprefix("lfo_bt_") for h in info.hooks))
    console.print(dists)
    for name, err in reg.failures:
        console.print(f"[red]failed:[/red] {escape(str(name))}: {escape(str(err))}")
    return 0
