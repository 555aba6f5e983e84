"""Stepped ground (docs/model.md, "Steps and stairs"), checked against an independent model.

``tests/reference.py`` rebuilds from the specification's text the treads, the body's
height ramp z_b, the footholds and the vertical sliders of support and swing legs
(``stepped_sliders``, ``stepped_footholds``); only x_D and the support flags come
from quadsym's flat laws.  On it stand the same checks as on flat ground, with the
body frame's vertical acceleration a_z = z_b'' v^2 on every mass:

- the whole robot's five (six) equations, from time differences and from the jets;
- each leg's power balance, where support legs now move vertically, so F_A does work;
- Jourdain's principle along x_D alone and along z_A alone;
- the energy identity: over a crossing from flat ground to flat ground in whole
  periods, the eight sliders' net work is M g sum_j Delta_j whatever the split.

Every crossing starts with all feet and the body on the ground before the first
edge (the body's ramp starts R/2 before it, the front feet land up to about 1 m
ahead of C) and ends with all of them beyond the last, and no foothold lands within
4 cm of an edge (the runtime's edge margin is 2 cm).  The septic law dips a few
micrometres below a higher tread just before touching down on it (its height term
vanishes as (1 - u)^4, the tread change sigma as (1 - u)^3), which the runtime may
report: the solves here do not turn its GaitWarnings into failures.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

import quadsym
from tests.cases import ASYMMETRIC, PAPER
from tests.reference import (
    finite_difference_motion,
    gait_events,
    gait_timing,
    ground_steps,
    jet_motion,
    piecewise_gauss,
    power_balance_residual,
    stepped_footholds,
    stepped_sliders,
    total_slider_power,
    virtual_power_terms,
    whole_robot_residuals,
)


@dataclass(frozen=True)
class Crossing:
    """A crossing: the ground by its own definition (``pairs``: edge X [m] and rise [m],
    written out here, not read back from quadsym), how quadsym is told it (``stairs``:
    the arguments of Ground.stairs, or None for Ground(steps=pairs)), the gait's
    fields, the solve's options and the number of whole periods from t = 0."""

    name: str
    robot: quadsym.Robot
    gait: dict
    pairs: tuple
    periods: int
    options: dict
    stairs: tuple | None = None
    ramp: float | None = None

    def reference_ground(self):
        """The ground as the reference takes it: the pairs and the ramp length."""
        return SimpleNamespace(steps=self.pairs, ramp=self.ramp)

    def quadsym_gait(self) -> quadsym.Gait:
        if self.stairs is not None:
            rise, tread, count, start = self.stairs
            ground = quadsym.Ground.stairs(rise, tread, count, start=start)
        elif self.ramp is not None:
            ground = quadsym.Ground(steps=self.pairs, ramp=self.ramp)
        else:
            ground = quadsym.Ground(steps=self.pairs)
        return quadsym.Gait(**self.gait, ground=ground)

    def reference_gait(self) -> quadsym.Gait:
        """The same gait on flat ground: the reference gets the steps as ``ground=``."""
        return quadsym.Gait(**self.gait)

    @property
    def end(self) -> float:
        return self.periods * gait_timing(self.robot, self.reference_gait()).tau


def stairs_pairs(rise: float, tread: float, count: int, start: float) -> tuple:
    """Edges at start + j tread, j = 0 .. count - 1, each of rise ``rise``."""
    return tuple((start + j * tread, rise) for j in range(count))


# The edge positions were chosen (by a scan of the reference's footholds) so that every
# foothold lies 4 cm or more from an edge.  Footholds depend on the robot and the duty
# only (X_f = X_C(t_td) + ..., with t_td v fixed by the duty), not on the speed.
CROSSINGS = [
    Crossing("step-up", PAPER, dict(v=0.12, swing_z="septic"), ((1.68, 0.03),), 3, {"criterion": "motor-power"}),
    Crossing(
        "step-down-quartic-duty85",
        PAPER,
        dict(v=0.12, swing_z="quartic", duty=0.85),
        ((1.65, -0.03),),
        4,
        {"criterion": "foot-force"},
    ),
    Crossing(
        "stairs-duty85",
        PAPER,
        dict(v=0.12, swing_z="septic", duty=0.85),
        stairs_pairs(0.02, 0.3, 5, 2.11),
        6,
        {"criterion": "motor-power"},
        stairs=(0.02, 0.3, 5, 2.11),
    ),
    Crossing(
        "stairs-quartic",
        PAPER,
        dict(v=0.12, swing_z="quartic"),
        stairs_pairs(0.02, 0.3, 5, 1.8),
        5,
        {"criterion": "foot-force"},
        stairs=(0.02, 0.3, 5, 1.8),
    ),
    Crossing(
        "step-up-fast-duty85",
        PAPER,
        dict(v=0.25, clearance=0.08, swing_z="septic", duty=0.85, swing_x="quintic"),
        ((1.65, 0.03),),
        4,
        {"criterion": "motor-power"},
    ),
    Crossing(
        "step-up-lateral-foot-force",
        PAPER,
        dict(v=0.12, swing_z="septic"),
        ((1.68, 0.03),),
        3,
        {"criterion": "foot-force", "lateral": True},
    ),
    Crossing(
        "asymmetric-lateral-ramp",
        ASYMMETRIC,
        dict(v=0.1, swing_z="septic"),
        ((1.64, 0.03),),
        4,
        {"criterion": "motor-power", "lateral": True},
        ramp=0.6,
    ),
]


def quiet_solve(robot, gait, t, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return quadsym.solve(robot, gait, t, **options)


def interior_times(crossing: Crossing, count: int, step: float = 3e-4) -> np.ndarray:
    """``count`` times spread over the crossing, none within 5 time-difference steps of
    an event (a lift-off, a touch-down, a ramp's start or end) or of the ends."""
    gait = crossing.reference_gait()
    events = gait_events(crossing.robot, gait, 0.0, crossing.end, crossing.reference_ground())
    t = np.linspace(0.0, crossing.end, count + 2)[1:-1] + 1e-3  # off the regular events
    near = np.min(np.abs(t[:, None] - events[None, :]), axis=1) < 5 * step
    return t[~near]


def every_instant_times(crossing: Crossing) -> np.ndarray:
    """Inside the crossing and at every event in it (where the new phase applies)."""
    gait = crossing.reference_gait()
    events = gait_events(crossing.robot, gait, 0.0, crossing.end, crossing.reference_ground())
    return np.unique(np.concatenate([events, np.linspace(0.0, crossing.end, 97)]))


@pytest.fixture(scope="module", params=CROSSINGS, ids=[c.name for c in CROSSINGS])
def crossing(request):
    """(crossing, runtime result at interior times, result at every instant)."""
    c = request.param
    gait = c.quadsym_gait()
    interior = quiet_solve(c.robot, gait, interior_times(c, 160), **c.options)
    instants = quiet_solve(c.robot, gait, every_instant_times(c), **c.options)
    return c, interior, instants


def weight_of(robot) -> float:
    return robot.total_mass * robot.g


# --- The reference on its own (no stepped-ground API needed) ------------------------


@pytest.mark.parametrize("duty", [0.75, 0.85])
@pytest.mark.parametrize("swing_z", ["quartic", "septic", (0, 0, 0, 64, -192, 192, -64)])
def test_the_reference_is_the_flat_model_on_flat_ground(duty, swing_z):
    """Edges of zero rise: x_D and the support flags are quadsym's, a support leg's z_A is
    z0 to the bit, and the swing leg's z_A follows the flat swing law to rounding."""
    from quadsym.dynamics.kinematics import slider_states
    from quadsym.model.gait import schedule

    gait = quadsym.Gait(v=0.12, swing_z=swing_z, duty=duty)
    tau = gait_timing(PAPER, gait).tau
    t = np.unique(np.concatenate([np.linspace(0.0, 2 * tau, 4001), gait_events(PAPER, gait, 0.0, 2 * tau)]))
    flat, support, _ = slider_states(schedule(PAPER, gait, horizon=float(t.max())), t)
    states, mine = stepped_sliders(PAPER, gait, t, ground=((1.0, 0.0), (2.2, 0.0)))
    assert np.array_equal(mine, support)
    assert np.array_equal(states[..., :3], flat[..., :3])
    assert np.array_equal(states[support][:, 3:], flat[support][:, 3:])
    for column, scale in ((3, 1e-14), (4, 1e-13), (5, 1e-12)):
        np.testing.assert_allclose(states[..., column], flat[..., column], rtol=0, atol=scale)
    # each foothold is where quadsym's flat foot is at the touch-down, and stays there
    rows = stepped_footholds(PAPER, gait, 0.0, 2 * tau, ground=((1.0, 0.0),))
    assert all(row[3] == 0.0 for row in rows)
    for name, touch, X, _ in rows:
        leg = int(name[1]) - 1
        start = max(touch, 0.0)
        after = np.array([start, (start + touch + gait.duty * tau) / 2])
        x_D = slider_states(schedule(PAPER, gait, horizon=float(after.max())), after)[0][:, leg, 0]
        foot = gait.v * after + PAPER.x_A[leg] + PAPER.k * (x_D - PAPER.x_A[leg])
        np.testing.assert_allclose(foot, X, rtol=0, atol=1e-12)


def test_the_reference_footholds_are_where_its_support_feet_stand():
    """The world position of every support foot (the pantograph from the reference's own
    slider states) is its foothold's X and the tread's Z for the whole stance."""
    for c in CROSSINGS:
        gait, ground = c.reference_gait(), c.reference_ground()
        robot = c.robot
        t = np.linspace(0.0, c.end, 3001)
        states, support = stepped_sliders(robot, gait, t, ground)
        steps = ground_steps(robot, gait, ground)
        z_b = steps.body(gait.v * t)[0]
        rows = stepped_footholds(robot, gait, 0.0, c.end, ground)
        timing = gait_timing(robot, gait)
        for leg in range(4):
            X = gait.v * t + robot.x_A[leg] + robot.k * (states[:, leg, 0] - robot.x_A[leg])
            Z = robot.k * robot.z_D - (robot.k - 1) * states[:, leg, 3] + robot.h + z_b
            for name, touch, X_f, Z_f in rows:
                if name != f"B{leg + 1}":
                    continue
                stance = support[:, leg] & (t >= touch) & (t < touch + gait.duty * timing.tau)
                np.testing.assert_allclose(X[stance], X_f, atol=1e-12)
                np.testing.assert_allclose(Z[stance], Z_f, atol=1e-12)
        # the crossing starts and ends on flat ground
        edges = np.array([X for X, _ in c.pairs])
        assert all(X_f < edges.min() for _, touch, X_f, _ in rows if touch <= timing.swing)
        ending = [X_f for _, touch, X_f, _ in rows if touch + gait.duty * timing.tau > c.end - 1e-9]
        lifting = stepped_footholds(robot, gait, c.end, c.end, ground)  # a foot lifting off at the end
        assert min(ending + [row[2] for row in lifting]) > edges.max()
        assert np.min(np.abs(np.array([r[2] for r in rows])[:, None] - edges)) >= 0.04


@pytest.mark.parametrize("c", CROSSINGS[:4], ids=[c.name for c in CROSSINGS[:4]])
def test_the_reference_meets_the_energy_identity(c):
    """The reference's own slider power, from the whole-robot sums alone, integrates to
    M g sum Delta over the crossing: its z_A, footholds and a_z are consistent.  Gauss
    quadrature on the smooth pieces between events reaches rounding (about 1e-12)."""
    gait, ground = c.reference_gait(), c.reference_ground()
    t, weights = piecewise_gauss(c.robot, gait, 0.0, c.end, ground)
    work = weights @ total_slider_power(c.robot, gait, t, ground)
    lifted = weight_of(c.robot) * sum(rise for _, rise in c.pairs)
    assert work == pytest.approx(lifted, rel=1e-10)


# --- The runtime against the reference ------------------------------------------------


def test_sliders_and_body_height_match_the_reference(crossing):
    """Positions to 1e-12 m, rates and accelerations to 1e-9 of their largest size (the
    reference's are analytic, so both sides are exact to rounding)."""
    c, _, result = crossing
    states, support = stepped_sliders(c.robot, c.reference_gait(), result.t, c.reference_ground())
    runtime = np.transpose(result.sliders, (2, 0, 1))  # (n, 4, 6) as the reference
    np.testing.assert_array_equal(result.support, support.T)
    for column in range(6):
        if column in (0, 3):
            np.testing.assert_allclose(runtime[..., column], states[..., column], rtol=0, atol=1e-12)
        else:
            scale = np.max(np.abs(states[..., column]))
            np.testing.assert_allclose(runtime[..., column], states[..., column], rtol=0, atol=1e-9 * scale + 1e-15)
    z_b = ground_steps(c.robot, c.reference_gait(), c.reference_ground()).body(c.gait["v"] * result.t)[0]
    np.testing.assert_allclose(result.body_height, z_b, rtol=0, atol=1e-12)
    assert np.max(np.abs(states[..., 4][support])) > 0  # support legs do move vertically


def test_footholds_match_the_reference_and_stand_on_the_treads(crossing):
    """On the interior grid, whose ends are no touch-down (whether a foothold taken at
    an end of the grid counts would be a matter of rounding).  A foothold is in use from
    its touch-down to the leg's next one, so a leg swinging at the start lists the one
    it left."""
    c, result, _ = crossing
    expected = stepped_footholds(c.robot, c.reference_gait(), result.t[0], result.t[-1], c.reference_ground())
    runtime = sorted(((f.leg, f.t, f.X, f.Z) for f in result.footholds), key=lambda row: (row[1], row[0]))
    assert [row[0] for row in runtime] == [row[0] for row in expected]
    np.testing.assert_allclose([row[1:] for row in runtime], [row[1:] for row in expected], rtol=0, atol=1e-12)
    assert any(row[1] < 0 for row in runtime)  # stances begun before t = 0 are there
    edges = np.array([X for X, _ in c.pairs])
    rises = np.array([rise for _, rise in c.pairs])
    for leg, _, X, Z in runtime:
        assert Z == pytest.approx(np.sum(rises[X >= edges]), abs=1e-15), (leg, X)


def test_whole_robot_balance(crossing):
    """All five equations (six with lateral friction) from time-differenced motion of the
    reference, as test_balance.py: 1e-7 of the weight.  a_z, about 1e-3 of g here, must
    enter: without it the residual would be 1e4 times the tolerance."""
    c, result, _ = crossing
    motion, support = finite_difference_motion(c.robot, c.reference_gait(), result.t, ground=c.reference_ground())
    np.testing.assert_array_equal(result.support, support.T)
    force, moment = whole_robot_residuals(c.robot, 0.0, result, motion)
    weight = weight_of(c.robot)
    checked = force if c.options.get("lateral") else force[:, [0, 2]]
    assert np.max(np.abs(checked)) < 1e-7 * weight
    assert np.max(np.abs(moment)) < 1e-7 * weight


def test_whole_robot_balance_at_every_instant(crossing):
    """From the position jets, at events included: rounding-level (1e-10 of the weight,
    as on flat ground).  Dropping a_z from the reference breaks it: the check sees a_z."""
    c, _, result = crossing
    motion, _ = jet_motion(c.robot, c.reference_gait(), result.t, ground=c.reference_ground())
    weight = weight_of(c.robot)
    columns = [0, 1, 2] if c.options.get("lateral") else [0, 2]
    force, moment = whole_robot_residuals(c.robot, 0.0, result, motion)
    assert np.max(np.abs(force[:, columns])) < 1e-10 * weight
    assert np.max(np.abs(moment)) < 1e-10 * weight * (c.robot.L1 + c.robot.L2)
    for leg in motion:
        del leg["vertical"]
    force, _ = whole_robot_residuals(c.robot, 0.0, result, motion)
    assert np.max(np.abs(force[:, 2])) > 1e3 * 1e-10 * weight


def test_per_leg_power_balance(crossing):
    """F_D x' + F_A z' + ground power + gravity and -m a_z power = dT_rel/dt, every leg,
    time differences (1e-7 of the terms' sizes, as test_balance.py)."""
    c, result, _ = crossing
    motion, _ = finite_difference_motion(c.robot, c.reference_gait(), result.t, ground=c.reference_ground())
    for leg in range(4):
        residual = power_balance_residual(c.robot, 0.0, result, motion, leg)
        assert np.max(np.abs(residual)) < 1e-7, f"B{leg + 1}"


def test_per_leg_power_balance_at_every_instant(crossing):
    c, _, result = crossing
    motion, support = jet_motion(c.robot, c.reference_gait(), result.t, ground=c.reference_ground())
    for leg in range(4):
        residual = power_balance_residual(c.robot, 0.0, result, motion, leg)
        assert np.max(np.abs(residual)) < 1e-8, f"B{leg + 1}"
        # a support leg's F_A does work now
        down = support[:, leg]
        assert np.max(np.abs(result.F_A[leg][down] * motion[leg]["slider"][down, 4])) > 1e-3


# |runtime - reference| <= RTOL * (sum of the absolute terms), as test_thrusts.py: the
# reference is good to about 1e-12 of that sum, the kernels to rounding.
RTOL = 1e-9
OUTPUTS = {"x": "F_D", "z": "F_A"}


@pytest.mark.parametrize("coordinate", list(OUTPUTS))
def test_each_slider_force_is_the_virtual_power_of_the_rest(crossing, coordinate):
    """Jourdain's principle with the body frozen, along x_D alone and along z_A alone,
    with a_z k added to every element's acceleration."""
    c, _, result = crossing
    gait, ground = c.reference_gait(), c.reference_ground()
    states, _ = stepped_sliders(c.robot, gait, result.t, ground)
    vertical = ground_steps(c.robot, gait, ground).body(gait.v * result.t)[2] * gait.v**2
    for leg in range(4):
        terms = virtual_power_terms(c.robot, 0.0, result, states[:, leg], leg, coordinate, vertical=vertical)
        error = getattr(result, OUTPUTS[coordinate])[leg] + sum(terms.values())
        scale = sum(np.abs(term) for term in terms.values())
        worst = int(np.argmax(np.abs(error) / scale))
        assert np.all(np.abs(error) <= RTOL * scale), (
            f"{OUTPUTS[coordinate]} of B{leg + 1} at t = {result.t[worst]:.6g} s: off by {error[worst]:.3g} N"
        )
        # without a_z the same comparison fails: the check sees it
        flat_terms = virtual_power_terms(c.robot, 0.0, result, states[:, leg], leg, coordinate)
        flat_error = getattr(result, OUTPUTS[coordinate])[leg] + sum(flat_terms.values())
        if coordinate == "z":
            assert np.any(np.abs(flat_error) > RTOL * scale), f"B{leg + 1}"


# --- The energy identity ------------------------------------------------------------
#
# Gauss-Legendre quadrature, 16 nodes on each quarter of every interval between two
# events (lift-offs, touch-downs, ramp ends), where the forces and rates are smooth:
# on the reference's own slider power it meets the identity to about 1e-12, where a
# trapezoid rule on 48 001 points leaves 1e-5 (the forces jump at the events).  The
# runtime's forces are exact to rounding, so 1e-8 of M g sum Delta leaves a wide
# margin and is still a thousand times tighter than the 1e-5 asked for.
ENERGY_CROSSINGS = [
    CROSSINGS[0],  # step up, septic, duty 3/4
    CROSSINGS[1],  # step down, quartic, duty 0.85: negative work
    Crossing(
        "three-stairs",
        PAPER,
        dict(v=0.12, swing_z="septic"),
        stairs_pairs(0.02, 0.3, 3, 1.62),
        4,
        {},
        stairs=(0.02, 0.3, 3, 1.62),
    ),
]


@pytest.mark.parametrize("criterion", ["motor-power", "foot-force"])
@pytest.mark.parametrize("c", ENERGY_CROSSINGS, ids=[c.name for c in ENERGY_CROSSINGS])
def test_net_slider_work_over_a_crossing_lifts_the_robot(c, criterion):
    """Over whole periods from flat ground to flat ground the eight sliders' net work is
    M g sum_j Delta_j, whatever the split; and at every node their summed power is the
    split-free power the reference gets from the whole-robot sums alone."""
    gait, ground = c.reference_gait(), c.reference_ground()
    t, weights = piecewise_gauss(c.robot, gait, 0.0, c.end, ground)
    result = quiet_solve(c.robot, c.quadsym_gait(), t, criterion=criterion)
    states, _ = stepped_sliders(c.robot, gait, t, ground)
    power = np.sum(result.F_D * states[:, :, 1].T + result.F_A * states[:, :, 4].T, axis=0)
    lifted = weight_of(c.robot) * sum(rise for _, rise in c.pairs)
    assert weights @ power == pytest.approx(lifted, rel=1e-8)
    size = np.sum(np.abs(result.F_D * states[:, :, 1].T) + np.abs(result.F_A * states[:, :, 4].T), axis=0)
    assert np.all(np.abs(power - total_slider_power(c.robot, gait, t, ground)) <= 1e-9 * size)


# --- Edges of zero rise are flat ground --------------------------------------------


@pytest.mark.parametrize("options", [{}, {"mu": 0.8}], ids=["no-mu", "mu"])
@pytest.mark.parametrize("duty", [0.75, 0.85])
def test_zero_rise_is_flat_ground_to_the_bit(duty, options):
    flat = quadsym.Gait(duty=duty)
    stepped = quadsym.Gait(duty=duty, ground=quadsym.Ground(steps=((1.0, 0.0),)))
    tau = gait_timing(PAPER, flat).tau
    t = np.unique(np.concatenate([np.linspace(0.0, 2 * tau, 801), gait_events(PAPER, flat, 0.0, 2 * tau)]))
    a = quiet_solve(PAPER, flat, t, **options)
    b = quiet_solve(PAPER, stepped, t, **options)
    for name in ("N", "F", "F_y", "F_D", "F_A", "support"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
