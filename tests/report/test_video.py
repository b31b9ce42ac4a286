"""`pushrec view --mp4/--gif`: the replay as a video, with the expected frames."""

from __future__ import annotations

import pytest

from pushrec_cosim.cli import main
from pushrec_cosim.report.video import frame_times

iio = pytest.importorskip("imageio.v3", reason="the [video] extra is not installed")


def test_gif_and_mp4_have_one_frame_per_tenth_of_a_second(fake_table3, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    gif, mp4 = tmp_path / "t3.gif", tmp_path / "t3.mp4"
    pages = set(fake_table3.glob("view-*.html"))
    assert main(["view", str(fake_table3), "--gif", str(gif), "--mp4", str(mp4),
                 "--fps", "10"]) == 0
    assert set(fake_table3.glob("view-*.html")) == pages  # a video only: no page
    frames = iio.imread(gif, index=None)
    assert frames.shape == (10, 360, 480, 3)  # 0.0 .. 0.9 s at 10 frames/s
    import imageio.v2 as v2

    reader = v2.get_reader(mp4)
    assert reader.count_frames() == 10
    assert reader.get_meta_data()["fps"] == pytest.approx(10.0)
    assert frames.std() > 10.0  # a picture, not a blank frame


def test_frame_times_cover_the_run():
    import pandas as pd

    from pushrec_cosim.recovery import columns as C

    t = frame_times(pd.DataFrame({C.T: [0.0, 0.5, 3.0]}), 25)
    assert len(t) == 76 and t[-1] == pytest.approx(3.0)


def test_a_bad_suffix_is_bad_input(fake_table3, tmp_path, capsys):
    assert main(["view", str(fake_table3), "--mp4", str(tmp_path / "t3.avi")]) == 2
    assert "mp4" in capsys.readouterr().err
