"""Videos written atomically: the one writer of ``render``, ``render --3d`` and ``replay``."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from vine_mujoco.config.outputs import atomic_path


def write_video(frames: list, out: Path, fps: int, name: str = "out") -> None:
    """Write ``frames`` (equal RGB arrays) to ``out`` (``.mp4`` or ``.gif``) atomically.

    An mp4 keeps the frames' size when it is even (H.264's 4:2:0 colour needs even sides);
    an odd side gets one row or column repeated at its edge, never a rescale. ``name`` is
    the option named in an error about ``out``.
    """
    video = np.asarray(frames)
    with atomic_path(out, name=name) as tmp:
        if out.suffix.lower() == ".mp4":
            pad = ((0, 0), (0, video.shape[1] % 2), (0, video.shape[2] % 2), (0, 0))
            video = np.pad(video, pad, mode="edge")
            imageio.mimsave(tmp, video, fps=fps, macro_block_size=1)
        else:
            imageio.mimsave(tmp, video, duration=1000 / fps, loop=0)
