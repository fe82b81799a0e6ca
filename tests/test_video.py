"""The one video writer: an mp4 keeps the frames' size; a gif too."""

import imageio.v2 as imageio
import numpy as np
import pytest

from vine_mujoco.report.video import write_video


@pytest.mark.parametrize("w, h, shape", [(240, 180, (180, 240)), (101, 75, (76, 102))])
def test_an_mp4_keeps_the_frames_size_without_a_rescale(tmp_path, w, h, shape):
    frames = [np.full((h, w, 3), 60 * k, np.uint8) for k in range(4)]
    frames[0][:, -1] = 255  # the last column: kept in place (and repeated when w is odd)
    out = tmp_path / "v.mp4"
    write_video(frames, out, fps=10)
    with imageio.get_reader(out) as reader:
        first = reader.get_data(0)
    assert first.shape[:2] == shape
    assert first[:, w - 1].mean() > 200 and first[:, w - 2].mean() < 60


def test_a_gif_keeps_the_frames_size(tmp_path):
    frames = [np.full((75, 101, 3), 60 * k, np.uint8) for k in range(3)]
    write_video(frames, tmp_path / "v.gif", fps=10)
    assert imageio.mimread(tmp_path / "v.gif")[0].shape[:2] == (75, 101)
