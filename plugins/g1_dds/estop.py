"""``lfo-bt estop --backend g1-dds``: ask every g1-dds backend on a domain to brake now.

It publishes one :class:`~plugins.g1_dds.idl_truth.EStop_` on ``rt/lfo_bt/estop`` (our own
topic, with a CRC of its reason) and keeps it there for ``--hold`` seconds once the
backends on the domain are discovered (up to 3 s of waiting), so a backend that is busy
still sees it; each backend brakes as on SIGINT (see :mod:`.backend`).  It is a
*soft* stop through our own software: the robot's own e-stop (its remote) stays the one to
trust.
"""

from __future__ import annotations

import argparse
import time
import zlib

__all__ = ["send_estop", "cli"]


def send_estop(network: str, domain: int, reason: str = "", hold_s: float = 0.5, discover_s: float = 3.0) -> int:
    """Publish the e-stop for ``hold_s`` seconds after the backends on the domain were
    discovered (at most ``discover_s`` of waiting: a sample written before a reader matched
    is lost on a loaded machine); returns how many readers matched."""
    from plugins.g1_dds.backend import TOPIC_ESTOP
    from plugins.g1_dds.idl_truth import EStop_
    from plugins.g1_dds.transport import DdsLink

    link = DdsLink(network, domain)
    writer = link.writer(TOPIC_ESTOP, EStop_)
    msg = EStop_(reason=reason, crc=zlib.crc32(reason.encode()) & 0xFFFFFFFF)
    deadline = time.monotonic() + discover_s
    while not writer.get_matched_subscriptions() and time.monotonic() < deadline:
        writer.write(msg)  # no reader yet: written anyway, in case one matched just now
        time.sleep(0.01)
    end = time.monotonic() + hold_s
    while True:  # repeated: a backend that joins late, or a lost sample, still hears it
        writer.write(msg)
        if time.monotonic() >= end:
            break
        time.sleep(0.02)
    return len(writer.get_matched_subscriptions())


class _Cli:
    help = "soft e-stop for g1-dds backends on a DDS domain"

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--network", default="lo", help="network interface (default: lo)")
        p.add_argument("--domain", type=int, default=0, help="DDS domain id (default 0)")
        p.add_argument("--reason", default="", help="said in the run's failure reason")
        p.add_argument("--hold", type=float, default=0.5, metavar="S", help="keep publishing for S seconds (default 0.5)")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        from lfo_bt.errors import BadInput
        from plugins.g1_dds import _need_cyclonedds
        from plugins.g1_dds.transport import interface_exists

        _need_cyclonedds()
        if not interface_exists(args.network):
            raise BadInput("--network", f"no network interface {args.network!r} on this machine")
        if not (0 <= args.domain <= 232):
            raise BadInput("--domain", f"{args.domain} is outside 0..232")
        n = send_estop(args.network, args.domain, args.reason, args.hold)
        print(f"e-stop sent on domain {args.domain} ({args.network}): {n} backend(s) listening")
        return 0


cli = _Cli()
