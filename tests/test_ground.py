"""quadsym.Ground and the solve's paths over stepped ground (docs/model.md, "Steps and
stairs"): the ground's own geometry against its definition, the refusals, the footholds
and clearances against the stairs' geometry, and the closed-form three-feet split
against the general one.  The physics checks (balances, Jourdain, energy) are in
test_steps.py."""

import math
import warnings

import numpy as np
import pytest

import quadsym
from quadsym.model.ground import smoothstep

ROBOT = quadsym.Robot.paper()
STEP_UP = quadsym.Ground(steps=((1.55, 0.03),))


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return quadsym.solve(*args, **kwargs)


def test_smoothstep_is_c2_and_its_derivatives_are_its_slopes():
    s = np.linspace(-0.5, 1.5, 20001)
    value, first, second = smoothstep(s)
    assert value[0] == 0.0 and value[-1] == 1.0
    np.testing.assert_allclose(np.gradient(value, s), first, atol=2e-6)
    inside = (s > 1e-3) & (s < 1.0 - 1e-3)  # the third derivative jumps at the ends
    np.testing.assert_allclose(np.gradient(first, s)[inside], second[inside], atol=1e-6)
    assert smoothstep(0.5)[0] == pytest.approx(0.5)
    for end in (0.0, 1.0):  # C2: rate and acceleration vanish at both ends
        assert smoothstep(end)[1] == 0.0 and smoothstep(end)[2] == 0.0


def test_tread_and_body_heights_follow_the_definition():
    ground = quadsym.Ground.stairs(0.02, 0.3, 5, start=2.0)
    assert ground.edges == pytest.approx([2.0, 2.3, 2.6, 2.9, 3.2])
    assert ground.total_rise == pytest.approx(0.1)
    X = np.array([1.99, 2.0, 2.29, 2.3, 5.0])
    np.testing.assert_allclose(ground.tread_height(X), [0.0, 0.02, 0.02, 0.04, 0.10])
    ramp = 2 * ROBOT.b + ROBOT.l
    assert ground.ramp_length(ROBOT) == pytest.approx(0.42)
    z_b, slope, curvature = ground.body_height(np.array([2.0 - ramp / 2, 2.0, 10.0]), ROBOT)
    assert z_b[0] == pytest.approx(0.0, abs=1e-15) and z_b[2] == pytest.approx(0.1)
    single = quadsym.Ground(steps=((2.0, 0.02),))
    X_C = np.linspace(1.5, 2.5, 100001)
    height, rate, _ = single.body_height(X_C, ROBOT)
    np.testing.assert_allclose(np.gradient(height, X_C), rate, atol=1e-8)
    assert single.body_height(2.0, ROBOT)[0] == pytest.approx(0.01)  # halfway up at the edge
    down = quadsym.Ground(steps=((1.0, -0.05),), ramp=0.3)
    assert down.ramp_length(ROBOT) == 0.3
    assert float(down.tread_height(1.0)) == -0.05  # z_g(X) = sum rise [X >= X_j]


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: quadsym.Ground(steps=((1.0, 0.1), (1.0, 0.1))), "two edges at X = 1"),
        (lambda: quadsym.Ground(steps=((1.0,),)), "(X, rise) pairs"),
        (lambda: quadsym.Ground(steps=5), "(X, rise) pairs"),
        (lambda: quadsym.Ground(steps=((1.0, math.nan),)), "Ground.steps rise"),
        (lambda: quadsym.Ground(steps=((1.0, 11.0),)), "within +-10 m"),
        (lambda: quadsym.Ground(ramp=0.0), "Ground.ramp must be > 0"),
        (lambda: quadsym.Ground(edge_margin=-1.0), "Ground.edge_margin"),
        (lambda: quadsym.Ground.stairs(0.02, 0.0, 3), "stairs tread"),
        (lambda: quadsym.Ground.stairs(0.02, 0.3, 0), "stairs count"),
        (lambda: quadsym.Ground.stairs(0.02, 0.3, 2.5), "stairs count"),
        (lambda: quadsym.Gait(ground=STEP_UP, slope=0.1), "slope = bank = 0"),
        (lambda: quadsym.Gait(ground=STEP_UP, bank=0.1), "slope = bank = 0"),
        (lambda: quadsym.Gait(ground=STEP_UP, a=0.01), "constant speed"),
        (lambda: quadsym.Gait(ground=((1.0, 0.1),)), "quadsym.Ground or None"),
    ],
)
def test_bad_ground_is_refused_in_one_line(make, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("+", r"\+")) as error:
        make()
    assert "\n" not in str(error.value)


def test_zero_rise_ground_is_flat_and_a_flat_slope_is_allowed():
    flat = quadsym.Ground(steps=((1.0, 0.0), (2.0, 0.0)))
    assert flat.flat and not quadsym.Gait(ground=flat).stepped
    assert quadsym.Gait(ground=flat, slope=0.1).slope == 0.1  # no edge, nothing to refuse


def test_footholds_stand_on_the_stairs_and_step_a_stride_apart():
    stairs = quadsym.Ground.stairs(0.02, 0.31, 5, start=1.63)
    gait = quadsym.Gait(v=0.12, swing_z="quartic", clearance=0.08, ground=stairs)
    t = np.linspace(0.0, 40.0, 4001)
    result = quiet_solve(ROBOT, gait, t)
    k = (ROBOT.L1 + ROBOT.L2) / ROBOT.L1
    stride = 4.0 * k * ROBOT.l / 3.0  # the body's travel in a period at duty 3/4
    for leg, name in enumerate(quadsym.LEGS):
        stances = [stance for stance in result.footholds if stance.leg == name]
        assert len(stances) >= 5
        assert np.diff([s.X for s in stances]) == pytest.approx(stride)
        assert np.diff([s.t for s in stances]) == pytest.approx(4 * result.T)
        front = ROBOT.b + ROBOT.l if leg < 2 else -ROBOT.b
        for stance in stances:
            X = gait.v * stance.t + ROBOT.x_A[leg] + k * (front - ROBOT.x_A[leg])
            assert stance.X == pytest.approx(X, abs=1e-12)
            assert stance.Z == pytest.approx(0.02 * np.sum(stance.X >= 1.63 + 0.31 * np.arange(5)), abs=1e-15)
    assert result.footholds[0].t < 0.0  # the stances standing at t = 0 began before it
    # the feet stand still in the world: a support foot's world height is its tread's
    X = gait.v * t + result.foot[0] + 0.0
    Z = ROBOT.h + result.body_height + result.foot[2]
    for leg in range(4):
        down = result.support[leg]
        np.testing.assert_allclose(Z[leg, down], stairs.tread_height(X[leg, down] - 1e-9), atol=1e-12)


def test_a_swing_over_a_riser_reports_its_height_above_the_riser_top():
    """At the instant a swing foot passes the edge, its world height less the riser's
    top is the clearance reported (recomputed from a solve at that instant)."""
    gait = quadsym.Gait(v=0.12, swing_z="quartic", clearance=0.08, ground=quadsym.Ground(steps=((1.55, 0.04),)))
    result = quiet_solve(ROBOT, gait, np.linspace(0.0, 32.0, 801))
    crossing = [swing for swing in result.swing_clearance if math.isfinite(swing.clearance)]
    assert sorted(swing.leg for swing in crossing) == ["B1", "B2", "B3", "B4"]  # each foot passes once
    for swing in crossing:
        assert swing.X_lowest == 1.55 and swing.t_lift < swing.t_lowest < swing.t_land
        at = quiet_solve(ROBOT, gait, [swing.t_lowest])
        leg = quadsym.LEGS.index(swing.leg)
        assert gait.v * swing.t_lowest + at.foot[0, leg, 0] == pytest.approx(1.55, abs=1e-5)
        height = ROBOT.h + at.body_height[0] + at.foot[2, leg, 0] - 0.04
        assert height == pytest.approx(swing.clearance, abs=1e-5)
    # a foot lifting off 5 cm behind the riser meets it low: the SPEC's path rises with
    # f(u) and the blend together, and a 5 cm clearance is not enough there
    low = quadsym.Gait(v=0.12, swing_z="quartic", clearance=0.05, ground=quadsym.Ground(steps=((1.55, 0.04),)))
    with pytest.warns(quadsym.GaitWarning, match=r"B2 lifting off at t = 10 s, passes 0.018\d* m below the edge"):
        hit = quadsym.solve(ROBOT, low, np.linspace(0.0, 32.0, 801))
    assert min(swing.clearance for swing in hit.swing_clearance) < 0.0


def test_a_foothold_near_an_edge_warns_with_its_leg():
    # B2 touches down at t = 4 s at X = 0.48 + 1.02 = 1.5 m
    gait = quadsym.Gait(v=0.12, swing_z="septic", ground=quadsym.Ground(steps=((1.51, 0.03),)))
    with pytest.warns(quadsym.GaitWarning, match=r"edge_margin = 0.02 m of an edge; the nearest: B2 at X = 1.5 m"):
        quadsym.solve(ROBOT, gait, np.linspace(0.0, 8.0, 201))


def test_a_step_beyond_the_legs_reach_is_refused_with_the_leg_and_the_instant():
    gait = quadsym.Gait(v=0.12, swing_z="septic", ground=quadsym.Ground(steps=((1.55, 0.5),)))
    with pytest.raises(ValueError, match=r"unreachable geometry: leg B\d needs \|AD\| = .* at t = .* over the stepped"):
        quadsym.solve(ROBOT, gait, np.linspace(0.0, 32.0, 101))


@pytest.mark.parametrize("criterion", ["motor-power", "all-motor-power", "actuator-force", "foot-force"])
def test_closed_form_three_feet_split_is_the_general_one(criterion):
    """Without mu the three-feet split is in closed form; with a mu no foot needs, the
    general solver (the criterion over the free direction, by eigen-decomposition) runs
    instead.  They must agree wherever the cones do not bind (away from touch-downs)."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", ground=STEP_UP)
    t = np.linspace(0.1, 31.9, 1201)
    closed = quiet_solve(ROBOT, gait, t, criterion=criterion)
    general = quiet_solve(ROBOT, gait, t, criterion=criterion, mu=1e3)
    free = np.all(np.where(closed.support, closed.mu_required, 0.0) < 1e2, axis=0)
    assert free.mean() > 0.95
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(getattr(closed, name)[:, free], getattr(general, name)[:, free], atol=1e-8)


@pytest.mark.parametrize("criterion", ["motor-power", "foot-force", "actuator-force"])
@pytest.mark.parametrize("duty", [0.75, 0.85])
def test_stepped_solver_on_one_tread_is_the_flat_solver(criterion, duty):
    """An edge far ahead sends the solve through the stepped path with every foot on one
    tread and the body level: it must give flat ground's forces."""
    t = np.linspace(0.0, 8.0, 321)
    flat = quiet_solve(ROBOT, quadsym.Gait(v=0.12, swing_z="septic", duty=duty), t, criterion=criterion)
    far = quadsym.Gait(v=0.12, swing_z="septic", duty=duty, ground=quadsym.Ground(steps=((1000.0, 0.03),)))
    stepped = quiet_solve(ROBOT, far, t, criterion=criterion)
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(getattr(stepped, name), getattr(flat, name), atol=1e-9)
    np.testing.assert_array_equal(stepped.support, flat.support)


def test_studies_that_do_not_take_steps_yet_refuse_them_in_one_line():
    gait = quadsym.Gait(v=0.12, swing_z="septic", ground=STEP_UP)
    calls = {"limit_slope": lambda: quadsym.limit_slope(ROBOT, gait)}
    for name, call in calls.items():
        with pytest.raises(ValueError, match=f"{name} does not take stepped ground") as error:
            call()
        assert "\n" not in str(error.value)


def test_the_readme_stairs_example_runs_and_its_climb_work_is_the_rise():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "Ground.stairs" in b)
    namespace = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)  # footholds near an edge, a touch-down pulled off
        exec(compile(block, "README.md", "exec"), namespace)
    res = namespace["res"]
    net = np.trapezoid(np.sum(res.F_D * res.xd + res.F_A * res.zd, axis=0), res.t)
    claimed = float(re.search(r"\((\d+\.\d) J for the five stairs above\)", text).group(1))
    climb = ROBOT.total_mass * ROBOT.g * 0.1
    assert f"{climb:.1f}" == f"{claimed:.1f}" and net == pytest.approx(climb, rel=1e-4)
    assert res.body_height[-1] == pytest.approx(0.1) and res.footholds[0].leg in quadsym.LEGS


def test_a_pulled_off_foot_over_steps_at_duty_three_quarters_says_what_walks():
    gait = quadsym.Gait(v=0.12, swing_z="septic", clearance=0.08, ground=STEP_UP)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", quadsym.GaitWarning)
        quadsym.solve(ROBOT, gait, np.linspace(0.0, 32.0, 3201))
    pulled = [str(w.message) for w in caught if w.message.kind == "pulled-off"]
    assert len(pulled) == 1 and pulled[0].endswith("walk steps with Gait.duty > 0.75")
    assert "use duty > 0.75" in quadsym.limit_speed(ROBOT, gait).reason
