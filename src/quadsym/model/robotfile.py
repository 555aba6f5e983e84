"""Robots (and optionally their gait) from TOML files, and NAME=VALUE overrides.

A file holds robot fields at the top level and, optionally, a ``[gait]`` table
with any of the gait's fields, a ``[gait.ground]`` table with stepped ground
(``steps = [[X, rise], ...]`` and/or ``stairs = {rise, tread, count, start}``,
``ramp``, ``edge_margin``) and a ``[split]`` table with the friction split's
(criterion, stiffness, lateral, mu).
"""

from __future__ import annotations

import dataclasses
import difflib
import tomllib
from importlib import resources
from pathlib import Path

from quadsym.model.gait import GAIT_FIELDS, PAPER_ORDER, Gait
from quadsym.model.ground import Ground
from quadsym.model.inputs import clip, short
from quadsym.model.robot import Robot

FIELDS = tuple(f.name for f in dataclasses.fields(Robot))
# A robot file is a few hundred bytes; beyond this it is not one (and is not read further).
MAX_ROBOT_FILE_BYTES = 1_000_000
TABLES = ("gait", "split")  # the tables a robot file may hold
SPLIT_FIELDS = ("criterion", "stiffness", "lateral", "mu")
GROUND_FIELDS = ("steps", "stairs", "ramp", "edge_margin")  # the [gait.ground] table
STAIRS_FIELDS = ("rise", "tread", "count", "start")  # its stairs = {...}


def suggestion(unknown, known, form: str = "{}") -> str:
    """' (did you mean X?)' with the known names closest to the unknown ones (difflib), or ''."""
    close = dict.fromkeys(match for name in unknown for match in difflib.get_close_matches(name, known, n=1))
    return f" (did you mean {' or '.join(form.format(name) for name in close)}?)" if close else ""


def paper_robot_text() -> str:
    return resources.files("quadsym").joinpath("robots/paper.toml").read_text()


def robot_from_toml(text: str, source: str = "robot file") -> Robot:
    """A Robot from TOML text: every field optional (paper defaults), none unknown."""
    return setup_from_toml(text, source)[0]


def setup_from_toml(text: str, source: str = "robot file") -> tuple[Robot, dict]:
    """(Robot, gait fields of the optional [gait] table) from TOML text."""
    return design_from_toml(text, source)[:2]


def design_from_toml(text: str, source: str = "robot file") -> tuple[Robot, dict, dict]:
    """(Robot, gait fields of the optional [gait] table, split fields of the optional
    [split] table) from TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source} is not valid TOML: {clip(str(exc), 200)}") from None
    split = _split_table(data.pop("split", {}), source)
    gait = data.pop("gait", {})
    if not isinstance(gait, dict):
        raise ValueError(f"{source}: 'gait' must be a table ([gait]) of {', '.join(GAIT_FIELDS)}")
    ground = _ground_table(gait.pop("ground"), source) if "ground" in gait else None
    tables = sorted(name for name, value in data.items() if isinstance(value, dict) and name not in FIELDS)
    if tables:
        named = ", ".join(f"[{name}]" for name in tables)
        raise ValueError(
            f"{source}: unknown table(s) {clip(named)}{suggestion(tables, TABLES, '[{}]')}; "
            f"a robot file holds robot fields, a [gait] and a [split] table"
        )
    unknown = sorted(set(data) - set(FIELDS))
    if unknown:
        raise ValueError(
            f"{source}: unknown robot field(s) {clip(', '.join(unknown))}{suggestion(unknown, FIELDS)}; "
            f"known: {', '.join(FIELDS)}"
        )
    unknown = sorted(set(gait) - set(GAIT_FIELDS))
    if unknown:
        close = suggestion(unknown, (*GAIT_FIELDS, "ground"))
        raise ValueError(
            f"{source}: unknown gait field(s) {clip(', '.join(unknown))} in [gait]{close}; "
            f"known: {', '.join(GAIT_FIELDS)} and a [gait.ground] table"
        )
    if ground is not None:
        gait["ground"] = ground
    try:
        Gait(**gait)  # validated here, so that the error names the file
    except ValueError as exc:
        raise ValueError(f"{source} [gait]: {exc}") from None
    try:
        return Robot(**data), gait, split
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def _split_table(split, source: str) -> dict:
    """The [split] table's fields, checked as quadsym.Split checks them."""
    from quadsym.dynamics.split import Split

    if not isinstance(split, dict):
        raise ValueError(f"{source}: 'split' must be a table ([split]) of {', '.join(SPLIT_FIELDS)}")
    unknown = sorted(set(split) - set(SPLIT_FIELDS))
    if unknown:
        raise ValueError(
            f"{source}: unknown split field(s) {clip(', '.join(unknown))} in [split]"
            f"{suggestion(unknown, SPLIT_FIELDS)}; known: {', '.join(SPLIT_FIELDS)}"
        )
    try:
        Split(**split)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{source} [split]: {exc}") from None
    return split


def _ground_table(ground, source: str) -> Ground:
    """The [gait.ground] table as a quadsym.Ground: the edges of ``steps`` and of
    ``stairs`` together (two at one X are refused), ``ramp`` and ``edge_margin``."""
    if not isinstance(ground, dict):
        raise ValueError(f"{source}: 'ground' in [gait] must be a table ([gait.ground]) of {', '.join(GROUND_FIELDS)}")
    unknown = sorted(set(ground) - set(GROUND_FIELDS))
    if unknown:
        raise ValueError(
            f"{source}: unknown ground field(s) {clip(', '.join(unknown))} in [gait.ground]"
            f"{suggestion(unknown, GROUND_FIELDS)}; known: {', '.join(GROUND_FIELDS)}"
        )
    steps, stairs = ground.get("steps", []), ground.get("stairs")
    if not isinstance(steps, list):
        raise ValueError(f"{source} [gait.ground]: steps must be a list of [X, rise] pairs [m], got {short(steps)}")
    edges = list(steps)
    if stairs is not None:
        if not isinstance(stairs, dict):
            raise ValueError(
                f"{source} [gait.ground]: stairs must be a table {{rise = .., tread = .., count = .., start = ..}}, "
                f"got {short(stairs)}"
            )
        unknown = sorted(set(stairs) - set(STAIRS_FIELDS))
        missing = [name for name in STAIRS_FIELDS[:3] if name not in stairs]
        if unknown or missing:
            wrong = (
                f"unknown field(s) {clip(', '.join(unknown))}{suggestion(unknown, STAIRS_FIELDS)}" if unknown else ""
            )
            wrong += ("; " if wrong else "") + (f"no {', '.join(missing)}" if missing else "")
            raise ValueError(
                f"{source} [gait.ground]: stairs has {wrong}; it takes rise, tread, count and optionally start"
            )
        try:
            edges += list(Ground.stairs(**stairs).steps)
        except ValueError as exc:
            raise ValueError(f"{source} [gait.ground]: {exc}") from None
    try:
        return Ground(steps=edges, ramp=ground.get("ramp"), edge_margin=ground.get("edge_margin", Ground().edge_margin))
    except ValueError as exc:
        raise ValueError(f"{source} [gait.ground]: {exc}") from None


def ground_to_toml(ground: Ground) -> list[str]:
    """The [gait.ground] table of a quadsym.Ground: its edges as ``steps`` (a flight of
    stairs too), the ramp where given and the edge margin where not the default."""
    lines = ["", "[gait.ground]"]
    if ground.steps:
        lines.append("steps = [" + ", ".join(f"[{x!r}, {rise!r}]" for x, rise in ground.steps) + "]")
    if ground.ramp is not None:
        lines.append(f"ramp = {ground.ramp!r}")
    if ground.edge_margin != Ground().edge_margin:
        lines.append(f"edge_margin = {ground.edge_margin!r}")
    return lines


def split_to_toml(split) -> list[str]:
    """The [split] table of a quadsym.Split: its fields that differ from the default."""
    from quadsym.dynamics.split import Split

    default = Split()
    lines = []
    if split.criterion != default.criterion:
        lines.append(f'criterion = "{split.criterion}"')
    if split.stiffness != default.stiffness:
        lines.append("stiffness = [" + ", ".join(repr(weight) for weight in split.stiffness) + "]")
    if split.lateral:
        lines.append("lateral = true")
    if split.mu is not None:
        lines.append(f"mu = {split.mu!r}")
    return ["", "[split]", *lines] if lines else []


def setup_to_toml(robot: Robot, gait: Gait | None = None, header: str = "", split=None) -> str:
    """TOML text of a robot (every field) and, optionally, its gait as a [gait] table
    (its ground, if any, as a [gait.ground] table) and its friction split as a
    [split] table (the fields that differ from the default), that ``load_setup``
    reads back exactly (floats by repr)."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    if lines:
        lines.append("")
    for name in FIELDS:
        value = getattr(robot, name)
        text = "[" + ", ".join(repr(float(v)) for v in value) + "]" if isinstance(value, tuple) else repr(float(value))
        lines.append(f"{name} = {text}")
    if gait is not None:
        swing_z = gait.swing_z
        swing_z = f'"{swing_z}"' if isinstance(swing_z, str) else "[" + ", ".join(repr(c) for c in swing_z) + "]"
        lines += ["", "[gait]", f"v = {gait.v!r}", f"clearance = {gait.clearance!r}", f"swing_z = {swing_z}"]
        lines.append(f'swing_x = "{gait.swing_x}"')
        for name in ("a", "slope", "bank"):
            if getattr(gait, name):
                lines.append(f"{name} = {getattr(gait, name)!r}")
        if gait.four_feet:
            lines.append(f"duty = {gait.duty!r}")
        if gait.order != PAPER_ORDER:
            lines.append("order = [" + ", ".join(f'"{name}"' for name in gait.order) + "]")
        if gait.ground is not None:
            lines += ground_to_toml(gait.ground)
    if split is not None:
        lines += split_to_toml(split)
    return "\n".join(lines) + "\n"


def load_robot(path: str | Path | None = None) -> tuple[Robot, Gait]:
    """(robot, gait) of a TOML robot file, read as ``--robot`` reads it: the robot's
    fields (those the file leaves out keep the paper's values) and its [gait] table
    (fields left out keep Gait's defaults).  None gives the shipped paper robot and
    the default gait.  Raises ValueError naming the file and the bad entry."""
    robot, gait_fields = load_setup(path)
    return robot, Gait(**gait_fields)


def load_split(path: str | Path | None = None):
    """The friction split (quadsym.Split) of a robot file's [split] table; the default
    split where the file has none (or for None, the shipped paper robot)."""
    from quadsym.dynamics.split import Split

    return Split(**load_design(path)[2])


def load_setup(path: str | Path | None) -> tuple[Robot, dict]:
    """(robot, gait fields) in ``path``, or the shipped paper robot and no gait fields when None."""
    return load_design(path)[:2]


def load_design(path: str | Path | None) -> tuple[Robot, dict, dict]:
    """(robot, gait fields, split fields) in ``path``, or the shipped paper robot and
    no gait or split fields when None."""
    if path is None:
        return design_from_toml(paper_robot_text(), "robots/paper.toml")
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_ROBOT_FILE_BYTES + 1)
        if len(data) > MAX_ROBOT_FILE_BYTES:
            raise ValueError(f"robot file {path} is larger than {MAX_ROBOT_FILE_BYTES:,} bytes; a robot file is small")
        text = data.decode("utf-8-sig")  # a byte-order mark is fine
    except OSError as exc:
        raise ValueError(f"cannot read robot file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"robot file {path} is not UTF-8 text (a TOML file is)") from None
    return design_from_toml(text, f"robot file {path}")


def parse_assignment(assignment: str) -> tuple[str, object]:
    """'NAME=VALUE' with VALUE in TOML syntax (a number, or a 4-item list for per-leg fields)."""
    name, sep, value = assignment.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ValueError(f"--set expects NAME=VALUE, got {short(assignment)}")
    if name not in FIELDS:
        raise ValueError(
            f"--set: unknown robot field {short(name)}{suggestion([name], FIELDS)}; known: {', '.join(FIELDS)}"
        )
    if "\n" in value or "\r" in value:
        raise ValueError(f"--set {name}: the value must be on one line, got {short(value)}")
    try:
        parsed = tomllib.loads(f"value = {value.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        raise ValueError(f"--set {name}: {short(value)} is not a number or a list of numbers") from None
    return name, parsed


def apply_assignments(robot: Robot, assignments) -> Robot:
    changes = dict(parse_assignment(a) for a in assignments or ())
    return robot.replace(**changes) if changes else robot
