"""Recording format ``video``: a plain video (mp4, webm, …) read with MediaPipe 0.10.14 and an
OpenCV CSRT tracker into the demonstration model.  Needs the ``video`` extra
(``pip install -e ".[video]"``); without it the format is still registered and says so."""

from __future__ import annotations

from lfo_bt import hookimpl

__all__ = ["lfo_bt_register_recording_formats"]


@hookimpl
def lfo_bt_register_recording_formats(register) -> None:
    """Register the video reader."""
    from plugins.video.reader import VideoReader

    register("video", VideoReader())
