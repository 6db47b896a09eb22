"""The Unitree G1 over DDS: backend ``g1-dds``, its emulator and its perception sources.

Registered through the ``lfo_bt`` entry point ``g1_dds = "plugins.g1_dds"``.  Importing this
package needs nothing beyond the core: Cyclone DDS (the ``hardware`` extra) is imported
when a backend is made, so ``lfo-bt plugins`` works on a machine without it.

Modules: :mod:`.idl` (Unitree's ``unitree_hg`` messages, our own types), :mod:`.crc` (their
CRC), :mod:`.joints` (motor slots, gains), :mod:`.transport` (DDS configuration and QoS),
:mod:`.safety` (limits), :mod:`.idl_api` / :mod:`.loco` (the locomotion service's velocity requests), :mod:`.perception` (perception sources; ``ground-truth``),
:mod:`.backend` (the backend), :mod:`.emulator` (``lfo-bt emulate g1``), :mod:`.estop`
(``lfo-bt estop``).  How to run it on a robot: docs/hardware.md.
"""

from __future__ import annotations

from typing import Any

from lfo_bt import hookimpl
from lfo_bt.errors import BadInput

__all__ = ["make_backend", "lfo_bt_register_backends", "lfo_bt_register_perception_sources"]


def _need_cyclonedds() -> None:
    try:
        import cyclonedds  # noqa: F401
    except ImportError:
        raise BadInput("g1-dds", "needs Cyclone DDS: pip install -e '.[hardware]' (cyclonedds==11.0.1)") from None


def make_backend(scene: str = "kitchen", mount: str = "fixed", **options: Any):
    """``g1-dds`` backend factory; options: mount (``lfo-bt run`` passes ``mobile`` unless told),
    network, domain, dry_run, mode, watchdog_ms, ..."""
    _need_cyclonedds()
    from plugins.g1_dds.backend import G1DdsBackend

    try:
        return G1DdsBackend(scene, mount=mount, **options)
    except TypeError as exc:  # an option this backend does not know
        raise BadInput("--backend-option", f"g1-dds: {exc}") from None


@hookimpl
def lfo_bt_register_backends(register) -> None:
    """Offer the G1 over DDS as backend ``g1-dds``."""
    register("g1-dds", make_backend)


@hookimpl
def lfo_bt_register_perception_sources(register) -> None:
    """Offer the emulator's ground truth as perception source ``ground-truth``."""

    def ground_truth(link: Any, **options: Any):
        from plugins.g1_dds.perception import GroundTruthSource

        return GroundTruthSource(link, **options)

    register("ground-truth", ground_truth)
