import dataclasses
import math

import pytest

import quadsym


def test_paper_defaults_match_spec(robot):
    assert (robot.m, robot.m1, robot.m2, robot.m3, robot.m4) == (51.0, 1.17, 1.37, 0.48, 0.88)
    assert (robot.m5, robot.m6, robot.m7, robot.m8, robot.m9, robot.m10) == (0.6, 0.2, 0.2, 0.2, 3.95, 1.42)
    assert (robot.L1, robot.L2, robot.l, robot.b, robot.h, robot.g) == (0.15, 0.45, 0.18, 0.12, 0.15, 9.81)
    assert robot.x_A == (0.06, 0.06, -0.06, -0.06)
    assert robot.y_A == (-0.25, 0.25, -0.25, 0.25)
    assert robot.y_D == (-0.28, 0.28, -0.28, 0.28)
    assert robot.d9 == (0.09, -0.09, 0.09, -0.09)
    assert robot.d10 == (0.06, -0.06, 0.06, -0.06)
    assert robot.z_D == -0.05


def test_derived_quantities(robot):
    assert robot.k == pytest.approx(4.0)
    # foot height k z_D - (k - 1) z0 must be -h
    assert robot.k * robot.z_D - (robot.k - 1) * robot.z0 == pytest.approx(-robot.h)
    assert robot.total_mass == pytest.approx(51.0 + 4 * 10.47)  # 10.47 kg per leg


def test_replace_changes_only_named_fields(robot):
    other = robot.replace(m=60.0, L2=0.40)
    assert (other.m, other.L2) == (60.0, 0.40)
    assert other.L1 == robot.L1 and robot.m == 51.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        other.m = 1.0  # frozen


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(m=-1.0), "Robot.m must be > 0"),
        (dict(m3=-0.1), "Robot.m3 must be >= 0"),
        (dict(L1=0.0), "Robot.L1 must be > 0"),
        (dict(h=math.nan), "Robot.h must be finite"),
        (dict(g=math.inf), "Robot.g must be finite"),
        (dict(l="long"), "Robot.l must be a real number"),
        (dict(x_A=(0.1, 0.2)), "Robot.x_A must hold 4 numbers"),
        (dict(y_D=(0.1, 0.2, math.nan, 0.3)), r"Robot.y_D\[2\] must be finite"),
        (dict(mass=3.0), "unknown Robot field"),
    ],
)
def test_bad_parameters_name_the_field(robot, changes, message):
    with pytest.raises(ValueError, match=message):
        robot.replace(**changes)


def test_bar_masses_can_follow_the_link_lengths():
    """scale_masses keeps each bar's mass per metre: bars 1 and 2 are L1 + L2 long,
    bar 3 L1, bar 4 L2 (docs/model.md, "Mass elements"); the rest keep their masses."""
    paper = quadsym.Robot.paper()
    longer = paper.replace(L1=0.17, L2=0.52, scale_masses=True)
    lengths = {"m1": (0.15 + 0.45, 0.17 + 0.52), "m2": (0.6, 0.69), "m3": (0.15, 0.17), "m4": (0.45, 0.52)}
    for name, (before, after) in lengths.items():
        assert getattr(longer, name) / after == pytest.approx(getattr(paper, name) / before, rel=1e-15)
    for name in ("m", "m5", "m6", "m7", "m8", "m9", "m10"):
        assert getattr(longer, name) == getattr(paper, name)
    assert paper.replace(L2=0.52).m4 == paper.m4  # the default keeps the masses
    assert paper.replace(L2=0.52, m4=2.0, scale_masses=True).m4 == 2.0  # a mass given wins
    assert longer.total_mass > paper.total_mass
    with pytest.raises(ValueError, match="scale_masses must be True or False"):
        paper.replace(L2=0.5, scale_masses="yes")
