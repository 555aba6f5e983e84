"""The gait-field table: every field of ``Gait`` as each layer sees it, in one place.

``Gait`` checks the values; the command line's gait options, the explorer's inputs,
robot files, sweeps (``dynamics.batch.designs``), titles and file metadata read this
table, so a new field is an entry here, its check in ``Gait.__post_init__`` and what
the gait's laws make of it (``model.gait`` and ``model.gait_laws``)."""

from __future__ import annotations

from typing import NamedTuple


class GaitField(NamedTuple):
    """One field of ``Gait``.

    name: also its key in a robot file's [gait] table and its sweep axis name.
    unit: SI, as ``Gait`` holds it ("" for a law, a ratio or the order).
    law: a swing law, chosen by name.  sweepable: a sweep can grid it (and, for a
    number, ``optimize`` bound it).  flag: its command-line option.  symbol: in
    figure titles ("" where the value is shown in words).  bounds: as ``Gait``
    checks them, in words.  description: what it is.
    label: the explorer's label.  degrees: typed and shown in degrees, held in
    radians.  slider: (start, end, step) of the explorer's slider in the shown
    unit, or None for a typed field.  metavar, detail: the option's placeholder
    and what its help adds about its values.  accelerating_only: only commands
    that honour an accelerating body take its option.
    """

    name: str
    unit: str
    law: bool
    sweepable: bool
    flag: str
    symbol: str
    bounds: str
    description: str
    label: str
    degrees: bool = False
    slider: tuple | None = None
    metavar: str | None = None
    detail: str = ""
    accelerating_only: bool = False

    @property
    def shown_unit(self) -> str:
        """The unit the command line and the explorer take it in."""
        return "deg" if self.degrees else self.unit


# The fields, in the order of ``Gait``'s own.
GAIT_FIELD_TABLE = (
    GaitField(
        "v", "m/s", False, True, "--v", "v", "> 0; 0 with a > 0", "body speed at t = 0",
        "v, body speed [m/s]", slider=(0.0, 0.5, 0.001),
    ),
    GaitField(
        "clearance", "m", False, True, "--clearance", "H", ">= 0", "peak swing-foot height H",
        "clearance H [m]", slider=(0.0, 0.1, 0.001),
    ),
    GaitField(
        "swing_z", "", True, True, "--swing-z", "", "", "foot height law during a swing",
        "swing law z (foot height)", metavar="LAW",
        detail="{laws}, or polynomial coefficients c0,c1,... of f(u), height = H f(u), u = s/T",
    ),
    GaitField(
        "a", "m/s^2", False, False, "--a", "a", "any; > 0 from rest", "constant body acceleration",
        "a, body acceleration [m/s^2]", detail="from speed --v at t = 0; 0 walks at constant speed",
        accelerating_only=True,
    ),
    GaitField(
        "swing_x", "", True, True, "--swing-x", "", "", "horizontal slider law during a swing",
        "swing law x (slider)", detail="paper (eq 14 for x_D) or quintic (minimum jerk)",
    ),
    GaitField(
        "slope", "rad", False, True, "--slope", "slope", "|slope| < pi/2; > 0 uphill", "ground slope along x",
        "slope [deg], > 0 uphill", degrees=True, slider=(-30.0, 30.0, 0.1), metavar="DEG",
    ),
    GaitField(
        "bank", "rad", False, True, "--bank", "bank", "|bank| < pi/2; > 0 left side higher", "ground bank along y",
        "bank [deg], > 0 left side higher", degrees=True, slider=(-30.0, 30.0, 0.1), metavar="DEG",
    ),
    GaitField(
        "duty", "", False, True, "--duty", "beta", "3/4 <= duty < 1", "fraction of the period each foot is down",
        "duty factor", slider=(0.75, 0.95, 0.005), metavar="BETA",
        detail="above 3/4 all four feet are down for (duty - 3/4) of the period after each touch-down",
    ),
    GaitField(
        "order", "", False, False, "--order", "", "", "the legs in the order they lift off",
        "swing order", metavar="B4,B2,B3,B1", detail="comma-separated; a rotation is the same gait started elsewhere",
    ),
)  # fmt: skip
GAIT_FIELDS = {field.name: field for field in GAIT_FIELD_TABLE}
# Fields the command line and the explorer take in degrees (the field is in radians).
DEGREE_OPTIONS = tuple(field.name for field in GAIT_FIELD_TABLE if field.degrees)
# The swing order is a tuple of leg names: neither a number nor a law.
NUMBER_FIELDS = tuple(field.name for field in GAIT_FIELD_TABLE if not field.law and field.name != "order")
SWEEPABLE_FIELDS = tuple(field.name for field in GAIT_FIELD_TABLE if field.sweepable)
LAW_FIELDS = tuple(field.name for field in GAIT_FIELD_TABLE if field.law)
