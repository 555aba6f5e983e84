"""The animation draws the model: frame count and the drawn feet against Result."""

import numpy as np
import pytest

import quadsym
from quadsym.model.gait import schedule
from quadsym.present.animation import MAX_FRAMES, draw, frames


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
        assert image.n_frames == 8 and image.size[0] >= 900  # large enough to read
    assert "animate:" not in capsys.readouterr().err  # no progress bar into a pipe or file


def test_animate_shows_its_progress_on_a_terminal_unless_told_not_to(tmp_path, capsys, monkeypatch):
    import sys

    from quadsym import cli

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert cli.main(["animate", "--fps", "1", "--out", str(tmp_path)]) == 0
    stderr = capsys.readouterr().err
    assert "animate: 100%" in stderr and "8/8 [" in stderr and "frame" in stderr
    assert cli.main(["animate", "--fps", "1", "--no-progress", "--out", str(tmp_path)]) == 0
    assert "animate:" not in capsys.readouterr().err


def test_legend_and_margin_text_are_clear_of_the_axes(robot, data):
    figure, update = draw(data, robot, "the paper's robot, v = 0.12 m/s, H = 0.05 m, x-law paper, z-law septic")
    margin_text = update(5)[-2]
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    (legend,) = figure.legends
    assert "stability margin" in margin_text.get_text()
    texts = [t.get_text() for t in legend.get_texts()]
    assert texts[:4] == list(quadsym.LEGS) and "open: swinging foot" in texts and "φ out of range" in texts
    for artist in (legend, margin_text, figure._suptitle):
        extent = artist.get_window_extent(renderer)
        assert figure.bbox.x0 <= extent.x0 and extent.x1 <= figure.bbox.x1
        assert figure.bbox.y0 <= extent.y0 and extent.y1 <= figure.bbox.y1
        for axes in figure.axes:
            overlap = extent.intersection(extent, axes.get_window_extent(renderer))
            assert overlap is None or overlap.width * overlap.height == 0, (artist, axes.get_title())


def test_the_swinging_foot_is_open_in_the_top_view(robot, data):
    from quadsym.present.animation import LEG_COLOURS

    figure, update = draw(data, robot)
    swinging = 0
    for i in range(data.t.size):
        feet = update(i)[4:8]
        for leg, foot in enumerate(feet):
            down = data.result.support[leg, i]
            assert foot.get_markerfacecolor() == (LEG_COLOURS[leg] if down else "white")
            swinging += not down
    assert swinging > 0


def _lab(colour) -> np.ndarray:
    """CIELAB (D65) of a matplotlib colour."""
    from matplotlib.colors import to_rgb

    rgb = np.array(to_rgb(colour))
    linear = np.where(rgb > 0.04045, ((rgb + 0.055) / 1.055) ** 2.4, rgb / 12.92)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ linear
    f = np.cbrt(xyz / np.array([0.95047, 1.0, 1.08883]))  # every colour here is far from black
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_phi_out_of_range_has_a_colour_of_its_own(robot, data):
    from matplotlib.colors import same_color

    from quadsym.present.animation import LEG_COLOURS, OUT_OF_RANGE

    for colour in LEG_COLOURS:
        assert np.linalg.norm(_lab(OUT_OF_RANGE) - _lab(colour)) > 50  # CIE76: clearly a different colour
    assert not data.outside.any()  # the paper's robot: within its ranges and their 4 deg slack
    strict = robot.replace(phi_slack=0.0)
    strict_data = frames(strict, quadsym.Gait(swing_z="septic"), fps=2.0, periods=1.0)
    figure, update = draw(strict_data, strict)
    leg, i = np.argwhere(strict_data.outside)[0]  # B1 leaves its range at the rear end of its stroke
    assert same_color(update(i)[leg].get_color(), OUT_OF_RANGE)


def test_bad_animation_options(robot):
    with pytest.raises(ValueError, match="fps must be"):
        frames(robot, quadsym.Gait(), fps=0.0)
    with pytest.raises(ValueError, match="periods must be"):
        frames(robot, quadsym.Gait(), periods=100)
    # a slow gait's long period: 60 fps over 20 periods of it is too many frames
    slow = quadsym.Gait(v=0.01)
    tau = schedule(robot, slow).tau
    assert 60 * 20 * tau > MAX_FRAMES
    with pytest.raises(ValueError, match=f"gives {round(60 * 20 * tau):,} frames; at most {MAX_FRAMES:,}"):
        frames(robot, slow, fps=60.0, periods=20.0)
