"""Rollout videos go through imageio's ffmpeg plugin: an H.264 mp4 with every frame, written atomically."""
from __future__ import annotations

import os

import numpy as np
import pytest

pytest.importorskip("imageio_ffmpeg")


def test_frames_written_as_h264_mp4(tmp_path):
    import imageio.v2 as imageio
    from v2a_sim.control.verdict.video import write
    frames = [np.full((48, 64, 3), 40 * k, np.uint8) for k in range(5)]
    path = tmp_path / "sub" / "v.mp4"  # the folder is made (`v2a compare --videos DIR`)
    assert write(frames, path, fps=10) == "imageio"
    assert os.listdir(path.parent) == ["v.mp4"]
    reader = imageio.get_reader(path)
    assert reader.get_meta_data()["codec"] == "h264"
    back = [f for f in reader]
    reader.close()
    assert len(back) == 5 and back[0].shape == (48, 64, 3)
    np.testing.assert_allclose([f.mean() for f in back], [40 * k for k in range(5)], atol=6)  # lossy, in order


def test_no_frames_is_an_error(tmp_path):
    from engine.errors import V2AError
    from v2a_sim.control.verdict.video import write
    with pytest.raises(V2AError, match="no frames"):
        write([], tmp_path / "v.mp4")
    assert not os.listdir(tmp_path)
