"""quadsym.present.links: a design as a URL query string, read back exactly, with each
bad field named and the rest of the design kept."""

import math

import pytest

import quadsym
from quadsym.present.links import Design, design_from_query, design_query, field_value
from tests.cases import ASYMMETRIC, CUSTOM_Z

DESIGNS = [
    Design(),
    Design(robot=quadsym.Robot.paper().replace(L2=0.42), gait=quadsym.Gait(swing_z="septic", clearance=0.03)),
    Design(
        robot=ASYMMETRIC,
        gait=quadsym.Gait(v=0.2, swing_z=CUSTOM_Z, swing_x="quintic", duty=0.85, order=("B1", "B3", "B2", "B4")),
        criterion="foot-force",
        stiffness=(1.0, 2.5),
        lateral=True,
    ),
    Design(gait=quadsym.Gait(v=0.1, a=0.01, slope=math.radians(5.0), bank=-0.1), lateral=True),
    Design(robot=quadsym.Robot.paper().replace(m=1 / 3, x_stroke=0.3), criterion="friction-ratio"),
    Design(gait=quadsym.Gait(swing_z="septic", duty=0.85), criterion="actuator-force", mu=0.6),
]


@pytest.mark.parametrize("design", DESIGNS, ids=range(len(DESIGNS)))
def test_a_design_reads_back_from_its_link_exactly(design):
    query = design_query(design)
    assert design_from_query(query) == (design, {})
    assert design_from_query("?" + query) == (design, {})


def test_the_issues_example_link_is_that_design():
    design, errors = design_from_query("swing_z=septic&clearance=0.05&L2=0.42")
    assert errors == {}
    assert design == Design(robot=quadsym.Robot.paper().replace(L2=0.42), gait=quadsym.Gait(swing_z="septic"))
    assert design_query(design) == "L2=0.42&swing_z=septic"  # robot fields first, then the gait


def test_the_default_design_is_the_empty_link():
    assert design_query(Design()) == ""
    assert design_from_query("") == (Design(), {})


def test_a_bad_field_is_named_with_the_apis_message_and_the_rest_is_kept():
    design, errors = design_from_query("L2=-1&clearance=0.03&v=fast&clearence=0.4&x_A=0.1,0.2&lateral=maybe")
    assert set(errors) == {"L2", "v", "clearence", "x_A", "lateral"}
    with pytest.raises(ValueError) as raised:
        quadsym.Robot.paper().replace(L2=-1.0)
    assert errors["L2"] == str(raised.value)
    assert "v expects a number" in errors["v"]
    assert "unknown field" in errors["clearence"] and "did you mean clearance" in errors["clearence"]
    assert "x_A" in errors["x_A"] and "lateral expects true or false" in errors["lateral"]
    assert design == Design(gait=quadsym.Gait(clearance=0.03))


def test_a_field_that_conflicts_with_an_earlier_one_is_refused_alone():
    design, errors = design_from_query("a=0.01&duty=0.85&criterion=friction-ratio&stiffness=1,0")
    assert design.gait == quadsym.Gait(a=0.01) and design.criterion == "friction-ratio"
    assert "needs a constant speed" in errors["duty"] and "stiffness" in errors["stiffness"]


def test_a_link_or_a_field_text_beyond_its_bound_is_refused_in_one_line():
    from quadsym.present.links import MAX_FIELD_TEXT, MAX_LINK_LENGTH

    long = "clearance=0.03&" * (MAX_LINK_LENGTH // 15 + 1)
    design, errors = design_from_query(long)
    assert design == Design() and list(errors) == ["link"]
    assert errors["link"] == f"a link holds at most {MAX_LINK_LENGTH:,} characters, got {len(long):,}; it was not read"
    # at the bound the link is read
    fits = ("clearance=0.03&" * (MAX_LINK_LENGTH // 15))[:-1]
    assert len(fits) <= MAX_LINK_LENGTH and design_from_query(fits) == (Design(gait=quadsym.Gait(clearance=0.03)), {})
    text = "1," * (MAX_FIELD_TEXT // 2) + "1"
    with pytest.raises(ValueError, match=f"^swing_z takes at most {MAX_FIELD_TEXT:,} characters, got {len(text):,}$"):
        field_value("swing_z", text)
    _, errors = design_from_query(f"swing_z={text}&v=0.1")
    assert set(errors) == {"swing_z"} and "at most" in errors["swing_z"]


def test_mu_reads_back_and_a_bad_mu_is_named():
    design, errors = design_from_query("mu=0.6&criterion=foot-force")
    assert errors == {} and design.mu == 0.6 and design.split["mu"] == 0.6
    assert design_query(design) == "criterion=foot-force&mu=0.6"
    _, errors = design_from_query("mu=-1")
    assert "mu (the feet's friction coefficient) must be > 0" in errors["mu"]
    design, errors = design_from_query("mu=0.5&lateral=true")
    assert errors == {} and design.split["mu"] == 0.5 and design.split["lateral"] is True


STEPPED = [
    Design(gait=quadsym.Gait(v=0.12, swing_z="septic", ground=quadsym.Ground(steps=((1.55, 0.03), (2.0, -0.03))))),
    Design(gait=quadsym.Gait(ground=quadsym.Ground.stairs(0.02, 0.3, 5, start=1.55 + 1 / 3, ramp=0.5))),
    Design(gait=quadsym.Gait(ground=quadsym.Ground(steps=((1.5, 0.03),), ramp=0.4, edge_margin=0.01)), mu=0.6),
    Design(gait=quadsym.Gait(ground=quadsym.Ground())),  # a ground without edges
    Design(gait=quadsym.Gait(ground=quadsym.Ground(ramp=0.5))),
]


@pytest.mark.parametrize("design", STEPPED, ids=range(len(STEPPED)))
def test_a_stepped_design_reads_back_from_its_link_exactly(design):
    query = design_query(design)
    assert design_from_query(query) == (design, {})


def test_the_ground_link_is_compact():
    design = STEPPED[0]
    assert design_query(design) == "swing_z=septic&ground=1.55:0.03,2.0:-0.03"
    assert design_query(STEPPED[2]) == "ground=1.5:0.03&ramp=0.4&edge_margin=0.01&mu=0.6"
    assert design_from_query("ground=1.55:0.03&ramp=0.5")[0].gait.ground == quadsym.Ground(((1.55, 0.03),), 0.5)


@pytest.mark.parametrize(
    "query, message",
    [
        (
            "ground=1.55",
            "^ground expects edges X:RISE \\[m\\] separated by commas, e.g. 1.55:0.03,2.0:-0.03, got '1.55'$",
        ),
        ("ground=1.55:0.03:1", "^ground expects edges X:RISE"),
        ("ground=1.55:up", "^ground expects edges X:RISE"),
        ("ground=1.5:0.03,1.5:0.02", "two edges at X = 1.5 m"),
        ("ground=1.5:20", "rise must lie within"),
        ("ground=1.5:nan", "Ground.steps rise"),
        ("ground=1.5:0.03&ramp=-1", "Ground.ramp must be > 0"),
        ("ground=1.5:0.03&edge_margin=-1", "Ground.edge_margin must be >= 0"),
        ("ground=1.5:0.03&ramp=0.1,0.2", "ramp expects one number"),
        ("slope=0.1&ground=1.5:0.03", "slope = bank = 0"),
    ],
)
def test_a_bad_ground_is_refused_in_one_line_under_its_name(query, message):
    design, errors = design_from_query(query)
    name = query.rsplit("&", 1)[-1].split("=")[0]
    assert list(errors) == [name] and "\n" not in errors[name]
    assert __import__("re").search(message, errors[name]), errors[name]
    if name == "ground":
        assert design.gait.ground is None  # the rest of the design as the link has it
    from quadsym.present.links import MAX_FIELD_TEXT

    _, errors = design_from_query("ground=" + "1.5:0.03," * (MAX_FIELD_TEXT // 9) + "9:0.01")
    assert errors["ground"].startswith(f"ground takes at most {MAX_FIELD_TEXT:,} characters")
