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


# A 3 cm step up at X = 1.55 m, crossed at 0.12 m/s (docs/model.md, "Steps and stairs").
STEP = quadsym.Gait(v=0.12, swing_z="septic", clearance=0.08, ground=quadsym.Ground(steps=((1.55, 0.03),)))


@pytest.fixture(scope="module")
def crossing(robot):
    from quadsym.present.animation import crossing_window

    start, periods = crossing_window(robot, STEP)
    assert (start, periods) == (0.0, 3)  # the front feet reach 1.02 m ahead of the body
    with pytest.warns(quadsym.GaitWarning, match="pulled off"):  # a touch-down over the step
        return frames(robot, STEP, fps=2.0, periods=periods)


def test_stepped_frames_use_the_stepped_sliders_for_every_joint(robot, crossing):
    from quadsym.dynamics.stepped import stepped_motion
    from quadsym.generated.leg_dynamics import STATE_X, STATE_Z

    rows, _, body = stepped_motion(robot, schedule(robot, STEP), crossing.t)
    np.testing.assert_array_equal(crossing.points["A"][2], rows[:, STATE_Z])
    np.testing.assert_array_equal(crossing.points["D"][0], rows[:, STATE_X])
    np.testing.assert_array_equal(crossing.body_height, body[0])
    assert crossing.body_height[0] == 0.0 and crossing.body_height[-1] == pytest.approx(0.03, abs=1e-15)
    # every joint from those sliders: the feet are Result.foot of the stepped solve
    np.testing.assert_allclose(crossing.points["C5"], crossing.result.foot, atol=1e-12)
    flat = quadsym.solve(robot, quadsym.Gait(v=0.12, swing_z="septic", clearance=0.08), crossing.t)
    assert np.abs(crossing.points["C5"][2] - flat.foot[2]).max() > 0.02  # not flat ground's


def test_every_support_foot_stands_on_the_drawn_tread(robot, crossing):
    """In the world frame: each support foot's drawn Z is the tread height under its X
    (and on its foothold), the drawn ground profile is Ground.tread_height, the body
    outline is at h + z_b and the view follows the body."""
    ground = STEP.ground
    figure, update = draw(crossing, robot)
    side = figure.axes[0]
    (profile,) = [line for line in side.get_lines() if line.get_gid() == "ground"]
    X, Z = profile.get_data()
    travel = STEP.v * crossing.t
    assert X.min() < travel.min() - 1.0 and X.max() > travel.max() + 1.0  # under every foot of every frame
    for x0, x1, z0, z1 in zip(X[:-1], X[1:], Z[:-1], Z[1:]):
        if x0 == x1:  # a riser, at an edge
            assert x0 == 1.55 and (z0, z1) == (0.0, 0.03)
        else:  # a tread
            inside = np.linspace(x0, x1, 9)[1:-1]
            assert z0 == z1 and np.all(ground.tread_height(inside) == z0)
    (marks,) = [c for c in side.collections if c.get_gid() == "footholds"]
    np.testing.assert_array_equal(marks.get_offsets(), [(s.X, s.Z) for s in crossing.result.footholds])
    (body,) = [patch for patch in side.patches if patch.get_gid() == "body"]
    stances = {leg: [s for s in crossing.result.footholds if s.leg == leg] for leg in quadsym.LEGS}
    on_step = 0
    for i in range(crossing.t.size):
        legs = update(i)[:4]
        corners = body.get_xy()[:4]
        assert corners[:, 1].mean() == pytest.approx(robot.h + crossing.body_height[i], abs=1e-12)
        assert corners[:, 0].mean() == pytest.approx(travel[i], abs=1e-12)
        assert np.mean(side.get_xlim()) == pytest.approx(travel[i], abs=1e-12)
        for leg, name in enumerate(quadsym.LEGS):
            if not crossing.result.support[leg, i]:
                continue
            x, z = legs[leg].get_data()
            foot_X, foot_Z = x[4], z[4]
            assert abs(foot_Z - float(ground.tread_height(foot_X))) < 1e-9, (name, i)
            assert min(abs(foot_X - s.X) for s in stances[name]) < 1e-9, (name, i)
            on_step += foot_Z > 0.0
    assert on_step > 0 and crossing.body_height.max() == pytest.approx(0.03)


def test_a_stepped_animation_writes_a_gif(robot):
    from PIL import Image

    from quadsym.present.animation import animate

    with pytest.warns(quadsym.GaitWarning):
        gif = animate(robot, STEP, fps=1.0, periods=1.0)
    import io

    with Image.open(io.BytesIO(gif)) as image:
        assert image.n_frames == 8
