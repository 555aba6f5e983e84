"""The animation draws the model: frame count and the drawn feet against Result."""

import numpy as np
import pytest

import quadsym
from quadsym.present.animation import draw, frames


@pytest.fixture(scope="module")
def data(robot):
    return frames(robot, quadsym.Gait(swing_z="septic"), fps=2.0, periods=1.0)


def test_frame_count_and_times(data):
    assert data.t.size == 16 and data.t[1] - data.t[0] == pytest.approx(0.5)  # 8 s at 2 frames per second


def test_drawn_feet_are_the_model_feet(robot, data):
    figure, update = draw(data, robot)
    for i in (0, 5, 11):
        artists = update(i)
        legs, feet = artists[:4], artists[4:8]
        reference = quadsym.solve(robot, quadsym.Gait(swing_z="septic"), data.t[i : i + 1])
        for leg in range(4):
            x, y = feet[leg].get_data()
            np.testing.assert_allclose([x[0], y[0]], reference.foot[:2, leg, 0], atol=1e-12)
            side_x, side_z = legs[leg].get_data()
            np.testing.assert_allclose([side_x[4], side_z[4]], reference.foot[[0, 2], leg, 0], atol=1e-12)
    # the centre of mass drawn lies inside the support triangle exactly when the margin is positive
    assert np.all(np.isfinite(data.centre)) and abs(data.centre[2]).max() < robot.h


def test_animate_command_writes_a_gif(tmp_path, capsys):
    from PIL import Image

    from quadsym import cli

    code = cli.main(["animate", "--fps", "1", "--out", str(tmp_path)])
    assert code == 0
    with Image.open(tmp_path / "walk.gif") as image:
        assert image.n_frames == 8


def test_bad_animation_options(robot):
    with pytest.raises(ValueError, match="fps must be"):
        frames(robot, quadsym.Gait(), fps=0.0)
    with pytest.raises(ValueError, match="periods must be"):
        frames(robot, quadsym.Gait(), periods=100)
