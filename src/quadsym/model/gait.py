"""The crawl gait with three feet always down (docs/model.md, "Gait").

``Gait`` holds the user's choices; ``schedule`` turns robot plus gait into a
``Schedule``, the numbers the slider laws need (phase durations, swing
coefficients, ...); ``quadsym.dynamics.kernels.sliders`` evaluates x_D, z_A and their
derivatives inside numba from ``Schedule.laws``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from quadsym.model.gait_fields import (
    DEGREE_OPTIONS,
    GAIT_FIELD_TABLE,
    GAIT_FIELDS,
    LAW_FIELDS,
    NUMBER_FIELDS,
    SWEEPABLE_FIELDS,
    GaitField,
)
from quadsym.model.gait_laws import (
    IS_FRONT,
    LAW_MATRICES,
    PAPER_DUTY,
    SliderLaws,
    gait_cases,
    laws_at_speed,
    phase_step,
    swing_conditions,
)
from quadsym.model.ground import Ground
from quadsym.model.inputs import choice, real
from quadsym.model.robot import Robot
from quadsym.model.swing import (
    SWING_X_LAWS,
    SWING_Z_LAWS,
    coefficients_from_conditions,
    swing_x_coefficients,
    swing_z_coefficients,
    swing_z_label,
)

# The paper's gait table (docs/model.md, "Gait"): the legs in the order they lift
# off (B4, B2, B3, B1), the phase in which each leg swings (B1..B4), the leg swinging
# in each phase, and the double-support pair of each phase, the side opposite the
# swing leg: right (B1, B3) in phases 0-1, left (B2, B4) in 2-3.
PAPER_ORDER = ("B4", "B2", "B3", "B1")
SWING_PHASE = (3, 1, 2, 0)
SWING_LEG = tuple(SWING_PHASE.index(phase) for phase in range(4))
DOUBLE_SUPPORT_FIRST = (0, 0, 1, 1)  # B1 or B2; the partner is two legs further (B3, B4)
LEG_NAMES = ("B1", "B2", "B3", "B4")


def period(phase_start: np.ndarray) -> float:
    """The gait period: the first four phases (fewer when a braking body cannot complete four) [s]."""
    return float(phase_start[min(4, phase_start.size - 1)])


# Times within this fraction of T after a phase boundary belong to the new phase.
BOUNDARY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Gait:
    """Body speed v [m/s] at t = 0, constant body acceleration a [m/s^2], peak
    swing-foot height ``clearance`` [m] and the swing laws.

    swing_z: the foot height over the ground is clearance * f(s/T) during a swing
    of duration T; "quartic" (eq 17.1, the default), "septic", or the
    coefficients (c0, c1, ...) of a polynomial f with f(0) = f(1) = 0,
    f'(0) = f'(1) = 0, f >= 0 and max f = 1 on [0, 1].
    swing_x: the horizontal slider during a swing; "paper" (eq 14 for x_D
    itself, the default) or "quintic" (the minimum-jerk polynomial).

    With a = 0 the gait is periodic; v = 0 with a > 0 starts from rest.

    slope, bank [rad]: the ground plane, which the body stays parallel to at height
    h.  slope > 0 walks uphill along x; bank > 0 has the left side (+y) higher.  In
    the body frame gravity is g (-sin slope, -cos slope sin bank, -cos slope cos
    bank); N is along the body's z axis, F along x, F_y along y.  A bank needs the
    lateral-friction model.

    duty: the fraction of the period each foot is down, 3/4 <= duty < 1 (3/4, the
    paper's, keeps three feet down at every instant).  The period is
    tau = k l / (duty v); each swing lasts (1 - duty) tau, the swing laws taken over
    that duration, and after each touch-down all four feet are down for
    (duty - 3/4) tau.  A duty above 3/4 needs a constant speed.
    order: the legs in the order they lift off, the first at t = 0 (the paper's
    B4, B2, B3, B1); a rotation of an order is the same gait started elsewhere.

    ground: a ``quadsym.Ground`` of treads and risers (None: flat).  The body walks in
    the world at X_C = v t, stays level, and follows the treads with a C2 blend over
    each edge; constant speed only, and neither slope nor bank.
    """

    v: float = 0.12
    clearance: float = 0.05
    swing_z: str | tuple = "quartic"
    a: float = 0.0
    swing_x: str = "paper"
    slope: float = 0.0
    bank: float = 0.0
    duty: float = PAPER_DUTY
    order: tuple = PAPER_ORDER
    ground: Ground | None = None

    def __post_init__(self):
        for name in NUMBER_FIELDS:
            object.__setattr__(self, name, real(f"Gait.{name}", getattr(self, name)))
        if self.a == 0.0 and not self.v > 0:
            raise ValueError(f"Gait.v must be > 0 (the body speed), got {self.v!r}")
        if self.v < 0:
            raise ValueError(f"Gait.v must be >= 0 (the body speed at t = 0), got {self.v!r}")
        if self.v == 0.0 and self.a <= 0:
            raise ValueError(f"Gait.a must be > 0 to start from rest (v = 0), got {self.a!r}")
        if self.clearance < 0:
            raise ValueError(f"Gait.clearance must be >= 0, got {self.clearance!r}")
        for name in ("slope", "bank"):
            if not abs(getattr(self, name)) < math.pi / 2.0:
                raise ValueError(f"Gait.{name} must lie within (-pi/2, pi/2) rad, got {getattr(self, name)!r}")
        if not PAPER_DUTY <= self.duty < 1.0:
            raise ValueError(
                f"Gait.duty must lie within [0.75, 1) (the fraction of the period a foot is down), got {self.duty!r}"
            )
        if self.duty != PAPER_DUTY and self.a != 0.0:
            raise ValueError(
                f"Gait.duty = {self.duty!r} needs a constant speed (Gait.a = 0): with four feet down the phases "
                f"of an accelerating body are not fixed by its displacement alone; got a = {self.a!r} m/s^2"
            )
        object.__setattr__(self, "order", swing_order(self.order))
        check_ground(self)
        choice("Gait.swing_x", self.swing_x, tuple(SWING_X_LAWS))
        coefficients = swing_z_coefficients(self.swing_z)
        if not isinstance(self.swing_z, str):
            object.__setattr__(self, "swing_z", coefficients)  # a hashable tuple of floats
        object.__setattr__(self, "_polynomial", coefficients)  # checked once, not a field

    @property
    def periodic(self) -> bool:
        return self.a == 0.0

    @property
    def four_feet(self) -> bool:
        """Whether all four feet are down for part of each phase (duty > 3/4)."""
        return self.duty != PAPER_DUTY

    @property
    def stepped(self) -> bool:
        """Whether the ground has an edge with a rise (else it is flat ground, bit for bit)."""
        return self.ground is not None and not self.ground.flat

    @property
    def swing_legs(self) -> tuple:
        """The leg (0..3) swinging in each phase 0..3."""
        return tuple(LEG_NAMES.index(name) for name in self.order)

    @property
    def swing_phases(self) -> tuple:
        """The phase (0..3) in which each leg B1..B4 swings."""
        return tuple(self.order.index(name) for name in LEG_NAMES)

    @property
    def swing_z_polynomial(self) -> tuple:
        """Coefficients (c0, c1, ...) of the foot-height law f(u)."""
        return self._polynomial

    @property
    def laws_label(self) -> str:
        """The swing laws in words, for titles and file metadata."""
        return title_from_texts({name: self.value_text(name) for name in LAW_FIELDS})

    def value_text(self, name: str) -> str:
        """One field's value as titles show it (a law by its name or its coefficients,
        the order as B4,B2,B3,B1)."""
        value = getattr(self, name)
        if name == "order":
            return ",".join(value)
        return swing_z_label(value) if name == "swing_z" else str(value)

    def field_text(self, name: str) -> str:
        """One field as 'name = value unit' (a law by its name), for file metadata."""
        field = GAIT_FIELDS[name]
        value = getattr(self, name)
        if field.law or name == "order":
            return f"{name} = {self.value_text(name)}"
        return f"{name} = {value!r} {field.unit}".rstrip()

    @property
    def metadata_text(self) -> str:
        """Every field, in the table's order (and the ground, if any): what a file's
        '# gait:' line says."""
        text = ", ".join(self.field_text(field.name) for field in GAIT_FIELD_TABLE)
        return text if self.ground is None else f"{text}, ground = {self.ground.text}"

    @property
    def title_text(self) -> str:
        """The fields a figure title shows, by symbol: the numbers (a only when the
        body accelerates), then the laws in words."""
        return self.title_text_without(())

    def title_text_without(self, omitted) -> str:
        """``title_text`` without the fields named in ``omitted`` (those a figure varies)."""
        texts = {field.name: self.value_text(field.name) for field in GAIT_FIELD_TABLE if field.name not in omitted}
        return title_from_texts(texts, self.periodic)


def check_ground(gait: Gait) -> None:
    """Stepped ground needs a level ground plane and a constant speed."""
    if gait.ground is None:
        return
    if not isinstance(gait.ground, Ground):
        raise ValueError(f"Gait.ground must be a quadsym.Ground or None, got {type(gait.ground).__name__}")
    if not gait.stepped:
        return
    if gait.slope != 0.0 or gait.bank != 0.0:
        raise ValueError(
            f"Gait.ground with steps needs slope = bank = 0 (steps on a slope or bank are not modelled), "
            f"got slope = {gait.slope!r}, bank = {gait.bank!r} rad"
        )
    if gait.a != 0.0:
        raise ValueError(f"Gait.ground with steps needs a constant speed (Gait.a = 0), got a = {gait.a!r} m/s^2")


def swing_order(order) -> tuple:
    """The swing order as a tuple of the four leg names, checked: a sequence of them, or
    one string 'B4,B2,B3,B1'."""
    names = order.split(",") if isinstance(order, str) else order
    try:
        names = tuple(str(name).strip() for name in names)
    except TypeError:
        names = ()
    if sorted(names) != list(LEG_NAMES):
        raise ValueError(
            f"Gait.order must name each leg B1..B4 once, in the order they lift off "
            f"(the paper's: {','.join(PAPER_ORDER)}), got {order!r}"
        )
    return names


def canonical_order(order) -> tuple:
    """An order's rotation that starts with B4: rotations are one gait started elsewhere."""
    names = swing_order(order)
    first = names.index("B4")
    return names[first:] + names[:first]


# The six cyclic swing orders, each as its rotation starting with B4 (the paper's first).
CYCLIC_ORDERS = tuple(("B4", *rest) for rest in itertools.permutations(("B1", "B2", "B3")))


# How a figure title names the swing laws (they have no symbol), the x-law first.
LAW_TITLE_WORDS = {"swing_x": "x-law", "swing_z": "z-law"}


def title_from_texts(texts: dict, periodic: bool = True) -> str:
    """A title's gait part from field name -> value as text, for the fields given: the
    numbers by symbol in the table's order (a only when the body accelerates), then
    the laws in words.  Also what replots a saved file's '# gait:' line."""
    numbers = [
        _number_title(field, texts[field.name])
        for field in GAIT_FIELD_TABLE
        if field.symbol and field.name in texts and not (field.name == "a" and periodic)
    ]
    numbers = [number for number in numbers if number]
    laws = [f"{word} {texts[name]}" for name, word in LAW_TITLE_WORDS.items() if name in texts]
    if texts.get("order", ",".join(PAPER_ORDER)) != ",".join(PAPER_ORDER):
        laws.append("order " + texts["order"].replace(",", "-"))
    return ", ".join([*numbers, *laws])


def _number_title(field: GaitField, text: str) -> str:
    """'v = 0.12 m/s'; a slope or bank in degrees, and nothing on flat ground; the duty
    factor only where it is not the paper's."""
    if field.name == "duty":
        return "" if float(text) == PAPER_DUTY else f"{field.symbol} = {text}"
    if field.name not in DEGREE_OPTIONS:
        return f"{field.symbol} = {text} {field.unit}"
    angle = float(text)
    return f"{field.symbol} {math.degrees(angle):.4g} deg" if angle else ""


# At most this many phases are tabulated for an accelerating gait.
MAX_PHASES = 1_000_000


@dataclass(frozen=True)
class Schedule:
    """The slider laws of one robot and gait (``laws``, the form the numba loops take)
    and the gait's ground and order.

    Phase k starts at phase_start[k], lasts phase_T[k] and starts at body speed
    phase_speed[k]; the leg swinging in it follows swing_coefficients[k] (its
    horizontal law).  A periodic gait (a = 0) tabulates one period, four rows,
    and phase k uses row k mod 4.
    """

    laws: SliderLaws
    slope: float = 0.0  # ground slope along x [rad]
    bank: float = 0.0  # ground bank along y [rad]
    duty: float = PAPER_DUTY  # fraction of the period a foot is down
    swing_legs: tuple = SWING_LEG  # the leg swinging in each phase
    swing_phases: tuple = SWING_PHASE  # the phase in which each leg swings
    ground: Ground | None = None  # stepped ground (None where the ground is flat)
    ramp: float = 0.0  # the body's blend length over an edge [m] (stepped ground)

    @property
    def stepped(self) -> bool:
        return self.ground is not None

    @property
    def periodic(self) -> bool:
        return bool(self.laws.periodic)

    @property
    def a(self) -> float:
        """Body acceleration [m/s^2]."""
        return float(self.laws.a)

    @property
    def stroke(self) -> float:
        """Support stroke l [m]."""
        return float(self.laws.l)

    @property
    def rear_end(self) -> np.ndarray:
        """x_D at the rear end of each leg's stroke [m]."""
        return self.laws.rear_end

    @property
    def phase_start(self) -> np.ndarray:
        """(K + 1,) [s]."""
        return self.laws.phase_start

    @property
    def phase_T(self) -> np.ndarray:
        """(K,) [s]."""
        return self.laws.phase_T

    @property
    def phase_speed(self) -> np.ndarray:
        """(K,) [m/s]."""
        return self.laws.phase_speed

    @property
    def swing_coefficients(self) -> np.ndarray:
        """(K, 6), the swing leg's x_D law in each phase."""
        return self.laws.swing_coefficients

    @property
    def swing_x_law(self) -> int:
        return int(self.laws.swing_x_law)

    @property
    def swing_T(self) -> np.ndarray:
        """Duration of the swing in each phase, (1 - duty) tau = 4 (1 - duty) phase_T [s]
        (the whole phase at the paper's duty factor)."""
        return self.laws.swing_T

    @property
    def four_feet(self) -> bool:
        """Whether all four feet are down after each touch-down (duty > 3/4)."""
        return self.duty != PAPER_DUTY

    @property
    def T(self) -> float:
        """Duration of the first phase [s] (of every phase at constant speed)."""
        return float(self.phase_T[0])

    @property
    def tau(self) -> float:
        """The gait period at constant speed; the first four phases otherwise [s]."""
        return period(self.phase_start)


def phase_durations(robot: Robot, gait: Gait, horizon: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(durations (K,), body speeds at the phase starts and the last end (K + 1,)).

    Every phase moves the body by a quarter of the stride, k l / 3 at the paper's duty
    factor (eq 12).  Constant speed: one period, four equal phases.  Accelerating
    (duty 3/4 only): phases until ``horizon`` [s], at least four.
    """
    step = phase_step(robot, gait.duty)
    if gait.periodic:
        return np.full(4, step / gait.v), np.full(5, gait.v)
    speeds, durations = [gait.v], []
    start = 0.0
    while start <= horizon or len(durations) < 4:
        v = speeds[-1]
        squared = v * v + 2.0 * gait.a * step
        if squared <= 0.0 or (v == 0.0 and gait.a < 0.0):
            if start >= horizon and durations:
                break  # the body stops later than asked about: fewer than four phases
            stop = start + v / -gait.a
            raise ValueError(
                f"the body stops at t = {stop:.6g} s (v = {gait.v:g} m/s, a = {gait.a:g} m/s^2), inside "
                f"the phase that starts at t = {start:.6g} s, which it cannot complete; "
                f"the time grid must end by {start:.6g} s"
            )
        v_next = math.sqrt(squared)
        durations.append(2.0 * step / (v + v_next))  # eq 12, free of cancellation
        speeds.append(v_next)
        start += durations[-1]
        if len(durations) > MAX_PHASES:
            raise ValueError(f"the time grid spans more than {MAX_PHASES} phases; shorten it")
    return np.array(durations), np.array(speeds)


def schedule(robot: Robot, gait: Gait, horizon: float = 0.0) -> Schedule:
    """The slider laws for robot and gait; an accelerating gait is tabulated
    phase by phase until ``horizon`` [s] (at least four phases)."""
    cases = gait_cases(robot, gait)
    if gait.periodic:  # as the batch kernels build it (model.gait_laws)
        conditions = swing_conditions(cases, 0, gait.v)
        coefficients = coefficients_from_conditions(LAW_MATRICES[cases.swing_x_law[0]], conditions)
        laws = laws_at_speed(cases, 0, gait.v, coefficients)
    else:
        laws = accelerating_laws(robot, gait, cases, horizon)
    return Schedule(
        laws=laws,
        slope=gait.slope,
        bank=gait.bank,
        duty=gait.duty,
        swing_legs=gait.swing_legs,
        swing_phases=gait.swing_phases,
        ground=gait.ground if gait.stepped else None,
        ramp=gait.ground.ramp_length(robot) if gait.stepped else 0.0,
    )


def accelerating_laws(robot: Robot, gait: Gait, cases, horizon: float) -> SliderLaws:
    """The slider laws of an accelerating body (duty 3/4): phase by phase until
    ``horizon``, each swing from the rear end to the front end of its stroke with the
    support legs' rate and acceleration at both ends (eq 13)."""
    k = cases.ratio[0]
    phase_T, speeds = phase_durations(robot, gait, horizon)
    rear_end = cases.rear_end[0]
    swinging = np.array(gait.swing_legs)[np.arange(phase_T.size) % 4]
    acceleration = np.full(phase_T.size, -gait.a / k)
    swing_T = phase_T * cases.swing_share[0]
    coefficients = swing_x_coefficients(
        gait.swing_x,
        swing_T,
        (rear_end[swinging], -speeds[:-1] / k, acceleration),
        (rear_end[swinging] + robot.l, -speeds[1:] / k, acceleration),
    )
    return SliderLaws(
        False,
        np.concatenate([[0.0], np.cumsum(phase_T)]),
        phase_T,
        speeds[:-1].copy(),
        cases.swing_x_law[0],
        np.ascontiguousarray(coefficients),
        cases.swing_z_polynomial[0],
        cases.swing_depth[0],
        cases.stroke[0],
        cases.z0[0],
        rear_end,
        gait.a,
        k,
        np.ascontiguousarray(swing_T),
        cases.swing_leg[0],
        cases.swing_phase[0],
        cases.stroke_divisor[0],
        cases.touch_down_lag[0],
    )


# Re-exported: the gait's table, constants and laws as the other layers import them.
__all__ = [
    "DEGREE_OPTIONS",
    "GAIT_FIELDS",
    "GAIT_FIELD_TABLE",
    "IS_FRONT",
    "LAW_FIELDS",
    "NUMBER_FIELDS",
    "PAPER_DUTY",
    "SWEEPABLE_FIELDS",
    "SWING_X_LAWS",
    "SWING_Z_LAWS",
    "Gait",
    "GaitField",
    "Schedule",
    "SliderLaws",
    "phase_step",
    "schedule",
]


def gravity_parts(g, slope, bank) -> tuple:
    """Gravity g (-sin slope, -cos slope sin bank, -cos slope cos bank) in the body frame
    as the kernels take it: (its share along -x, which acts as a body acceleration
    g sin slope; its share along -z, g cos slope cos bank; its y component,
    -g cos slope sin bank).  Exactly (0, g, 0) on flat ground.  Floats or arrays."""
    along_x = g * np.sin(slope)
    down = g * np.cos(slope) * np.cos(bank)
    sideways = 0.0 - g * np.cos(slope) * np.sin(bank)  # 0.0 - 0.0: +0 on flat ground
    return along_x, down, sideways
