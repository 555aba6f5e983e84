"""What the commands write: files kept in memory until all succeeded, CSV and JSON
text, the metadata lines every file carries, and figure files."""

from __future__ import annotations

import csv
import dataclasses
import datetime
import io
import json
import math
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from quadsym import __version__
from quadsym.model.gait import GAIT_FIELDS, Gait, title_from_texts
from quadsym.model.gait_laws import stride_change
from quadsym.model.quantities import PLOTTABLE_SCALARS, SWEEP_SCALARS, with_unit
from quadsym.model.robot import FIELD_UNITS, Robot

SWEEP_LABELS = {name: with_unit(q) for name, q in PLOTTABLE_SCALARS.items()}
# Units of the robot and gait fields a sweep or an optimisation varies, and of the sweep scalars.
FIELD_AND_SCALAR_UNITS = {
    **FIELD_UNITS,
    "v": "m/s",
    "clearance": "m",
    "rise": "m",
    "tread": "m",
    **{q.name: q.unit for q in SWEEP_SCALARS},
}


class Outputs:
    """Files to write, kept in memory until everything succeeded: no partial output."""

    def __init__(self):
        self.files: dict[str, bytes] = {}

    def add(self, name: str, content) -> None:
        self.files[name] = content.encode() if isinstance(content, str) else content

    def add_figure(self, figure, stem: str, title: bool = True) -> None:
        """A figure's files (PNG and the like, from ``plots.figure_files``)."""
        from quadsym.present import plots

        for name, content in plots.figure_files(figure, stem, title=title).items():
            self.add(name, content)

    def commit(self, directory: Path) -> list[Path]:
        """Write every file, or none: stage them all, then move them into place,
        putting back what was there should a move fail."""
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"cannot create the output directory {directory}: {exc.strerror or exc}") from None
        for name in self.files:
            if (directory / name).is_dir():
                raise ValueError(f"cannot write {directory / name}: a directory of that name is in the way")
        try:
            staging = Path(tempfile.mkdtemp(prefix=".quadsym-", dir=directory))
        except OSError as exc:
            raise ValueError(f"cannot write to the output directory {directory}: {exc.strerror or exc}") from None
        placed = []  # (target, backup or None)
        try:
            for name, content in self.files.items():
                (staging / name).write_bytes(content)
            for name in self.files:
                target, backup = directory / name, staging / f"{name}.previous"
                had = target.exists()
                if had:
                    os.replace(target, backup)
                placed.append((target, backup if had else None))
                os.replace(staging / name, target)
            return [target for target, _ in placed]
        except OSError as exc:
            for target, backup in reversed(placed):
                target.unlink(missing_ok=True)
                if backup is not None and backup.exists():
                    os.replace(backup, target)
            raise ValueError(f"cannot write to the output directory {directory}: {exc.strerror or exc}") from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)


def command_progress(total: int, enabled: bool, label: str, unit: str):
    """A progress bar on stderr over a command's ``total`` steps, counted in ``unit``s,
    set up as the sweeps' (``studies.sweep.progress_bar``), which counts cases."""
    from tqdm.auto import tqdm

    disable = not enabled or total <= 1
    return tqdm(total=total, desc=label, unit=unit, disable=disable, file=sys.stderr, leave=True, dynamic_ncols=True)


def json_text(payload) -> str:
    """Strict JSON: NaN and infinities become null."""

    def clean(value):
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, (float, np.floating)):
            return float(value) if math.isfinite(value) else None
        if isinstance(value, np.integer):
            return int(value)
        if isinstance(value, np.bool_):
            return bool(value)
        return value

    return json.dumps(clean(payload), indent=2, allow_nan=False)


def csv_text(header, rows, metadata=()) -> str:
    """CSV text; ``metadata`` lines (each starting with '# ') come first."""
    buffer = io.StringIO()
    for line in metadata:
        buffer.write(line + "\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def cell(value) -> str:
    """A CSV cell: booleans as True/False, floats exactly (repr)."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def number(value) -> str:
    """A float exactly (repr), anything else as str."""
    return repr(float(value)) if isinstance(value, (float, np.floating)) else str(value)


def changed_fields(robot: Robot) -> list[str]:
    """'name=value' of the robot fields that differ from the paper's robot."""
    paper = Robot.paper()
    return [
        f"{f.name}={getattr(robot, f.name)!r}"
        for f in dataclasses.fields(Robot)
        if getattr(robot, f.name) != getattr(paper, f.name)
    ]


def robot_label(robot: Robot, omitted=()) -> str:
    """The robot in a few words, for figure subtitles: the paper's, or what differs from
    it, leaving out the fields named in ``omitted`` (those a figure varies)."""
    return changes_label([change for change in changed_fields(robot) if change.split("=")[0] not in omitted])


def changes_label(changed: list[str]) -> str:
    """'the paper's robot', with the first three of ``changed`` ('name=value') named."""
    if not changed:
        return "the paper's robot"
    shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3 else "")
    return f"the paper's robot with {shown}"


def design_subtitle(robot: Robot, gait: Gait, omitted=()) -> str:
    """Robot, speed, swing laws and clearance, for figure subtitles; a field named in
    ``omitted`` (a swept one) is not shown, since the figure varies it; and the stride
    and period where the geometry changed them."""
    parts = (robot_label(robot, omitted), gait.title_text_without(omitted))
    return ", ".join(part for part in parts if part) + stride_note(robot, gait, omitted) + ground_note(gait, omitted)


def ground_note(gait: Gait, omitted=()) -> str:
    """'; 5 stairs of 0.02 m every 0.3 m from X = 1.5 m' over stepped ground (a swept
    rise or tread by name), the edges themselves for other ground, nothing on flat."""
    ground = gait.ground
    if ground is None or not ground.steps or (ground.flat and "rise" not in omitted):
        return ""
    shape = ground.stairs_shape
    if shape is None:
        return f"; {ground.text}"
    rise, tread, count, start = shape
    rise_text = "rise" if "rise" in omitted else f"{rise:g} m"
    if count == 1:
        return f"; a step of {rise_text} at X = {start:g} m"
    tread_text = "tread" if "tread" in omitted else f"{tread:g} m"
    return f"; {count} stairs of {rise_text} every {tread_text} from X = {start:g} m"


def stride_note(robot: Robot, gait: Gait, omitted=()) -> str:
    """'; stride 1.2 m, period 10 s (the paper's robot: 0.96 m, 8 s)' when the robot's
    geometry or the duty factor changed the body's travel per period, k l / duty (4 k l / 3
    in the paper), and so the period at speed v; nothing where a figure varies them or v."""
    change = stride_change(robot, gait)
    if change is None or {"L1", "L2", "l", "v", "duty"} & set(omitted):
        return ""
    stride, paper_stride = change
    return (
        f"; stride {stride:.4g} m, period {stride / gait.v:.4g} s "
        f"(the paper's robot: {paper_stride:.4g} m, {paper_stride / gait.v:.4g} s)"
    )


def metadata_lines(robot: Robot, gait: Gait, **extra) -> list[str]:
    """What made a file, as '# ' lines: version, robot fields that differ from the paper's, gait, options."""
    changed = changed_fields(robot)
    lines = [
        f"# quadsym {__version__}",
        "# robot: the paper's" + (" with " + ", ".join(changed) if changed else ""),
        f"# gait: {gait.metadata_text}",
    ]
    lines += [f"# {name}: {value}" for name, value in extra.items()]
    lines.append(f"# date: {datetime.date.today().isoformat()}")
    return lines


# A robot change 'name=value' starts after ', ' (tuple values hold ', ' too); so does a gait field 'name = value'.
_NEXT_CHANGE = re.compile(r", (?=\w+=)")
_NEXT_GAIT_FIELD = re.compile(r", (?=\w+ = )")


def subtitle_from_metadata(lines, omitted=()) -> str:
    """``design_subtitle`` of the robot and gait that a file's metadata lines (from
    ``metadata_lines``) name, leaving out the fields in ``omitted``; "" without them."""
    found = dict(line[2:].partition(": ")[::2] for line in lines if line.startswith("# ") and ": " in line)
    parts = []
    if "robot" in found:
        changes = found["robot"].partition(" with ")[2]
        named = [c for c in _NEXT_CHANGE.split(changes) if c and c.split("=")[0] not in omitted]
        parts.append(changes_label(named))
    own_speed = found.get("figures", "at the gait's speed") != "at the gait's speed"
    if own_speed:  # figures at each design's own limit speed: the gait's v is not theirs
        omitted = (*omitted, "v")
    if "gait" in found:
        texts = {}
        for item in _NEXT_GAIT_FIELD.split(found["gait"]):
            name, _, value = item.partition(" = ")
            if name in GAIT_FIELDS and name not in omitted:
                unit = GAIT_FIELDS[name].unit
                texts[name] = value.removesuffix(f" {unit}") if unit else value
        parts.append(title_from_texts(texts))  # a saved sweep is at constant speed
    return ", ".join(part for part in parts if part) + (f"; figures {found['figures']}" if own_speed else "")


def out_directory(text: str) -> Path:
    """--out as a directory (made when the files are written), checked."""
    if not text.strip():
        raise ValueError("--out must name a directory, got an empty string")
    directory = Path(text)
    if directory.exists() and not directory.is_dir():
        raise ValueError(f"--out {text} exists and is not a directory")
    return directory
