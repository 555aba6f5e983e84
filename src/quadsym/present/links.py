"""A design as a link: the robot, the gait and the friction split as a URL query string
(``swing_z=septic&clearance=0.05&L2=0.42``), and back.

Only what differs from the paper's robot, the default gait and the default split is
written, floats by repr, so that a link reads back exactly.

Stepped ground (``Gait.ground``) is three fields: ``ground`` the edges as X:RISE pairs
[m] separated by commas (``ground=1.55:0.03,2.0:-0.03``; empty: a ground without
edges), ``ramp`` [m] (empty: the default 2 b + l) and ``edge_margin`` [m].  A ramp or
margin without a ground gives a ground without edges, flat until edges are given.  Reading applies each field
on its own: a bad value gets the API's own one-line message under its name, and the
rest of the design is as the link has it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from urllib.parse import parse_qsl, urlencode

from quadsym.dynamics.split import Split
from quadsym.model.gait import GAIT_FIELDS, Gait
from quadsym.model.ground import Ground
from quadsym.model.inputs import short
from quadsym.model.robot import PER_LEG_FIELDS, Robot
from quadsym.model.robotfile import suggestion

ROBOT_NAMES = tuple(f.name for f in dataclasses.fields(Robot))
# The friction split's options and their defaults (solve's).
SPLIT_DEFAULTS = {"criterion": "motor-power", "stiffness": (1.0, 1.0), "lateral": False, "mu": None}
# The gait's ground as link fields, with their values on flat ground (Ground's defaults).
GROUND_DEFAULTS = {"ground": None, "ramp": None, "edge_margin": Ground().edge_margin}
KNOWN = (*ROBOT_NAMES, *GAIT_FIELDS, *GROUND_DEFAULTS, *SPLIT_DEFAULTS)
# A link of every field at full float precision is about 2 000 characters (a 32-term
# height law included); longer ones are refused whole, a field's text past its own bound.
MAX_LINK_LENGTH = 8192
MAX_FIELD_TEXT = 2000


@dataclass(frozen=True)
class Design:
    """What a link holds: the robot, the gait and solve's friction-split options."""

    robot: Robot = field(default_factory=Robot.paper)
    gait: Gait = field(default_factory=Gait)
    criterion: str = "motor-power"
    stiffness: tuple = (1.0, 1.0)
    lateral: bool = False
    mu: float | None = None  # the feet's friction coefficient; None: unbounded

    @property
    def split(self) -> dict:
        return {"criterion": self.criterion, "stiffness": self.stiffness, "lateral": self.lateral, "mu": self.mu}


def field_text(value) -> str:
    if value is None:  # mu unbounded, the default ramp
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return ",".join(field_text(item) for item in value)
    return repr(value) if isinstance(value, float) else str(value)


def design_value(design: Design, name: str):
    """A field's value in a design, wherever it lives: the robot, the gait or the split."""
    if name in ROBOT_NAMES:
        return getattr(design.robot, name)
    if name in GAIT_FIELDS:
        return getattr(design.gait, name)
    if name in GROUND_DEFAULTS:
        ground = design.gait.ground
        if ground is None:
            return GROUND_DEFAULTS[name]
        return ground.steps if name == "ground" else getattr(ground, name)
    if name in SPLIT_DEFAULTS:
        return getattr(design, name)
    raise ValueError(f"unknown field {short(name)}{suggestion([name], KNOWN)}")


def ground_text(steps) -> str:
    """The edges as a link writes them: '1.55:0.03,2.0:-0.03' (floats by repr)."""
    return ",".join(f"{field_text(float(x))}:{field_text(float(rise))}" for x, rise in steps)


def ground_steps(text: str) -> tuple:
    """The edges of a link's ground text, ((X, rise), ...); '' for none."""
    if not text:
        return ()
    steps = []
    for pair in text.split(","):
        parts = pair.split(":")
        try:
            if len(parts) != 2:
                raise ValueError
            steps.append((float(parts[0]), float(parts[1])))
        except ValueError:
            raise ValueError(
                f"ground expects edges X:RISE [m] separated by commas, e.g. 1.55:0.03,2.0:-0.03, got {short(text)}"
            ) from None
    return tuple(steps)


def design_query(design: Design) -> str:
    """The query string of a design: its fields that differ from the defaults."""
    default = Design()
    pairs = [(name, design_value(design, name)) for name in KNOWN]
    changed = [(name, value) for name, value in pairs if value != design_value(default, name)]
    texts = [(name, ground_text(value) if name == "ground" else field_text(value)) for name, value in changed]
    return urlencode(texts, safe=",:")


def _numbers(name: str, text: str) -> tuple:
    try:
        return tuple(float(part) for part in text.split(","))
    except ValueError:
        raise ValueError(f"{name} expects a number or comma-separated numbers, got {short(text)}") from None


def field_value(name: str, text: str):
    """A field's value from its text in a link."""
    if len(text) > MAX_FIELD_TEXT:
        raise ValueError(f"{name} takes at most {MAX_FIELD_TEXT:,} characters, got {len(text):,}")
    if name in ("swing_x", "criterion", "order"):
        return text
    if name == "swing_z":
        return text if text.replace("_", "").isalpha() else _numbers(name, text)
    if name == "lateral":
        if text not in ("true", "false"):
            raise ValueError(f"lateral expects true or false, got {short(text)}")
        return text == "true"
    if name == "mu" and text.strip().lower() in ("", "none", "unbounded"):
        return None
    if name == "ground":
        return ground_steps(text)
    if name == "ramp" and text.strip().lower() in ("", "none"):
        return None
    numbers = _numbers(name, text)
    if name in PER_LEG_FIELDS or name == "stiffness":
        return numbers
    if len(numbers) != 1:
        raise ValueError(f"{name} expects one number, got {short(text)}")
    return numbers[0]


def with_field(design: Design, name: str, value) -> Design:
    """The design with one field set (the value as the API takes it), checked as the
    API checks it: a bad value raises the API's own ValueError."""
    if name not in KNOWN:
        raise ValueError(f"unknown field {short(name)}{suggestion([name], KNOWN)}")
    if name in ROBOT_NAMES:
        return dataclasses.replace(design, robot=design.robot.replace(**{name: value}))
    if name in GAIT_FIELDS:
        return dataclasses.replace(design, gait=dataclasses.replace(design.gait, **{name: value}))
    if name in GROUND_DEFAULTS:
        return dataclasses.replace(
            design, gait=dataclasses.replace(design.gait, ground=with_ground(design, name, value))
        )
    split = {**design.split, name: value}
    Split(**split)
    return dataclasses.replace(design, **{name: tuple(value) if name == "stiffness" else value})


def with_ground(design: Design, name: str, value) -> Ground | None:
    """The design's ground with one of its link fields set (Ground checks it).  Edges
    given, even none, make a ground; no edges (None), the default ramp and margin
    make flat ground (None)."""
    fields = {key: design_value(design, key) for key in GROUND_DEFAULTS}
    fields[name] = value
    if fields["ground"] is None and all(fields[key] == GROUND_DEFAULTS[key] for key in ("ramp", "edge_margin")):
        return None
    return Ground(fields["ground"] or (), fields["ramp"], fields["edge_margin"])


def design_from_query(query: str, base: Design | None = None) -> tuple[Design, dict]:
    """(the design, the errors by field name) of a query string (a leading '?' is
    fine) over ``base`` (default: the default design, which an empty query gives).  A
    query longer than MAX_LINK_LENGTH is not read: the design is ``base``, and the
    error is under "link"."""
    design = Design() if base is None else base
    errors = {}
    if len(query) > MAX_LINK_LENGTH:
        errors["link"] = f"a link holds at most {MAX_LINK_LENGTH:,} characters, got {len(query):,}; it was not read"
        return design, errors
    for name, text in parse_qsl(query.lstrip("?"), keep_blank_values=True):
        try:
            design = with_field(design, name, field_value(name, text) if name in KNOWN else text)
        except ValueError as exc:
            errors[name] = str(exc)
    return design, errors


__all__ = [
    "Design",
    "design_from_query",
    "design_query",
    "design_value",
    "field_text",
    "field_value",
    "ground_steps",
    "ground_text",
    "with_field",
]
