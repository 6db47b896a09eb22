"""Offscreen rendering of a MuJoCo scene: PNG snapshots and MP4 videos.

Why its own module: headless machines need an EGL context, and MuJoCo picks its OpenGL
platform once, from ``MUJOCO_GL``, when ``mujoco`` is first imported.  If something
imported ``mujoco`` before us without ``MUJOCO_GL`` and there is no display, we switch
MuJoCo's classic renderer to its EGL context class instead of failing inside
``mjr_makeContext``.  MP4 encoding uses the ``ffmpeg`` binary shipped by the
pip-installable ``imageio-ffmpeg``.
"""

from __future__ import annotations

import io
import logging
import os
from pathlib import Path

import mujoco
import numpy as np

__all__ = ["offscreen_renderer", "png_bytes", "Mp4Writer"]

log = logging.getLogger("lfo_bt.plugins.mujoco_render")


def _use_egl_if_headless() -> None:
    if os.environ.get("DISPLAY"):
        return
    from mujoco.rendering.classic import gl_context

    current = getattr(gl_context, "GLContext", None)
    if current is not None and not getattr(current, "__module__", "").startswith("mujoco.glfw"):
        return  # EGL or OSMesa already chosen through MUJOCO_GL

    try:
        from mujoco.egl import GLContext as EGLContext
    except ImportError as exc:  # pragma: no cover - depends on the machine
        log.warning("no display and no EGL (%s); set MUJOCO_GL=osmesa", exc)
        return
    if gl_context.GLContext is not EGLContext:
        gl_context.GLContext = EGLContext
        log.debug("headless: MuJoCo renderer switched to EGL")


def offscreen_renderer(model: mujoco.MjModel, width: int = 640, height: int = 480) -> mujoco.Renderer:
    """A ``mujoco.Renderer`` that works without a display (EGL when headless)."""
    _use_egl_if_headless()
    width = min(width, model.vis.global_.offwidth)
    height = min(height, model.vis.global_.offheight)
    return mujoco.Renderer(model, height=height, width=width)


def png_bytes(rgb: np.ndarray) -> bytes:
    """Encode an RGB image (H×W×3, uint8) as PNG."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    return buf.getvalue()


class Mp4Writer:
    """Frames in, H.264 MP4 out (through ``imageio-ffmpeg``'s bundled ffmpeg)."""

    def __init__(self, path: str | Path, width: int, height: int, fps: float = 30.0):
        try:
            import imageio_ffmpeg
        except ImportError as exc:
            raise RuntimeError("MP4 recording needs the 'imageio-ffmpeg' package (pip install imageio-ffmpeg)") from exc
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.frames = 0
        self._gen = imageio_ffmpeg.write_frames(
            str(self.path),
            (width, height),
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            macro_block_size=8,
            ffmpeg_log_level="error",
        )
        self._gen.send(None)

    def add(self, rgb: np.ndarray) -> None:
        self._gen.send(np.ascontiguousarray(rgb))
        self.frames += 1

    def close(self) -> Path:
        self._gen.close()
        return self.path
