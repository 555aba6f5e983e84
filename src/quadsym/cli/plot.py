"""quadsym plot: a saved sweep replotted without recomputing, with constraint contours and the optimum."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import FIELD_AND_SCALAR_UNITS, SWEEP_LABELS, Outputs, subtitle_from_metadata
from quadsym.model.gait import LAW_FIELDS
from quadsym.model.inputs import clip, short
from quadsym.model.quantities import SWEEP_SCALARS

NAME = "plot"
HELP = "replot a saved sweep (sweep.csv) without recomputing: a scalar, constraint contours and the optimum"
EXAMPLES = """examples:
  quadsym plot out/sweep.csv --scalar peak_F_A
  quadsym plot out/sweep.csv --scalar v_max --contour peak_F_A=1100 --optimum best/optimum.json
                                                 the limit speed, where peak_F_A = 1100 N, and the optimum"""
DESIGN = False  # reads a file: no robot, gait or friction-split options
# The largest sweep or optimum file read (a sweep of about 4 million cases); a device
# such as /dev/zero is refused here instead of read for ever.
MAX_FILE_BYTES = 1_000_000_000


def add_arguments(parser) -> None:
    options.add_title_option(parser)
    parser.add_argument("sweep_file", metavar="SWEEP.CSV", help="a sweep file that 'quadsym sweep' wrote")
    parser.add_argument("--scalar", metavar="NAME", required=True, help="the scalar to plot, e.g. v_max")
    parser.add_argument(
        "--contour",
        metavar="NAME=LIMIT",
        action="append",
        default=[],
        help="a constraint line where scalar NAME equals LIMIT, e.g. peak_F_A=1100; repeat for more",
    )
    parser.add_argument("--optimum", metavar="FILE", help="an optimum.json that 'quadsym optimize' wrote: marked")


@dataclass(frozen=True)
class SavedSweep:
    """A sweep read back from the CSV file that ``quadsym sweep`` writes: its axes
    (field -> values; a swing-law axis holds the laws' labels), ``valid`` and every
    plottable scalar (``scalars``, name -> values), each of the grid's shape, and the
    file's metadata lines."""

    axes: dict
    valid: np.ndarray
    scalars: dict
    metadata: list

    def __getattr__(self, name):  # a scalar as an attribute, as of a SweepResult (what sweep_figure reads)
        try:
            return self.__dict__["scalars"][name]
        except KeyError:
            raise AttributeError(name) from None


def read_sweep(path) -> SavedSweep:
    """The sweep in the CSV file at ``path``: 1 or 2 grid fields, rows in the order
    ``quadsym sweep`` writes them (the last field fastest)."""
    lines = _text(path, "sweep file").splitlines()
    metadata = [line for line in lines[: next((i for i, ln in enumerate(lines) if not ln.startswith("#")), 0)]]
    table = [row for row in csv.reader(lines[len(metadata) :]) if row]
    if not table:
        raise ValueError(f"sweep file {path} holds no header line; give the sweep.csv that 'quadsym sweep' wrote")
    header = [name.split(" [")[0] for name in table[0]]
    scalars = [q.name for q in SWEEP_SCALARS]
    first = next((i for i, name in enumerate(header) if name in scalars), None)
    if first is None or "valid" not in header:
        raise ValueError(
            f"{path} is not a sweep file: its columns {clip(', '.join(header))} hold no sweep scalars and no valid"
        )
    names = header[:first]
    if not 1 <= len(names) <= 2:
        got = f"{len(names)} grid fields ({', '.join(names)})" if names else "no grid field before its scalars"
        raise ValueError(f"{path} is a sweep over {got}; quadsym plot draws a sweep over 1 or 2 fields")
    rows = table[1:]
    if not rows:
        raise ValueError(f"{path} holds no cases, only its header")
    for number, row in enumerate(rows, start=len(metadata) + 2):
        if len(row) != len(header):
            raise ValueError(f"{path} line {number} has {len(row)} cells; its header has {len(header)}")
    columns = {name: [row[i] for row in rows] for i, name in enumerate(header)}
    axes = {name: _axis(path, name, columns[name]) for name in names}
    shape = tuple(axis.size for axis in axes.values())
    _check_grid(path, axes, columns, shape, len(rows))
    valid = np.array([cell == "True" for cell in columns["valid"]]).reshape(shape)
    plottable = {name: _numbers(path, name, columns[name]).reshape(shape) for name in SWEEP_LABELS if name in columns}
    return SavedSweep(axes=axes, valid=valid, scalars=plottable, metadata=metadata)


def _text(path, what: str) -> str:
    try:
        with Path(path).open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise ValueError(f"{what} {path} is larger than {MAX_FILE_BYTES:,} bytes; quadsym plot reads no more")
        return data.decode("utf-8-sig")
    except OSError as exc:
        raise ValueError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{what} {path} is not UTF-8 text") from None


def _axis(path, name: str, cells: list) -> np.ndarray:
    """A grid field's distinct values, in the order they first appear (a law axis as its labels)."""
    distinct = list(dict.fromkeys(cells))
    if name in LAW_FIELDS:
        axis = np.empty(len(distinct), dtype=object)
        axis[:] = distinct
        return axis
    return _numbers(path, name, distinct)


def _numbers(path, name: str, cells: list) -> np.ndarray:
    try:
        return np.array([float(cell) if cell else math.nan for cell in cells])
    except ValueError:
        bad = next(cell for cell in cells if not _is_number(cell))
        raise ValueError(f"{path}: column {name} holds {short(bad)}, not a number") from None


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _check_grid(path, axes: dict, columns: dict, shape: tuple, count: int) -> None:
    """The rows must be the grid's cases in C order, the way ``quadsym sweep`` writes them."""
    grid = " x ".join(str(size) for size in shape)
    problem = f"{path} is not a sweep grid: its {count} rows are not the {grid} cases of {', '.join(axes)}"
    if math.prod(shape) != count:
        raise ValueError(problem)
    for name, axis, index in zip(axes, axes.values(), np.indices(shape).reshape(len(shape), -1)):
        expected = [str(value) for value in axis[index]] if axis.dtype == object else axis[index]
        found = columns[name] if axis.dtype == object else _numbers(path, name, columns[name])
        if not np.array_equal(np.asarray(found), np.asarray(expected)):
            raise ValueError(problem + " in the order quadsym sweep writes them (the last field fastest)")


def read_optimum(path, names: list) -> dict:
    """The record in an optimum.json that ``quadsym optimize`` wrote, whose fields must be the sweep's ``names``."""
    try:
        record = json.loads(_text(path, "optimum file"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"optimum file {path} is not JSON: {clip(str(exc))}") from None
    fields = record.get("x") if isinstance(record, dict) else None
    if not isinstance(fields, dict) or not all(isinstance(v, (int, float)) for v in fields.values()):
        raise ValueError(
            f"{path} is not an optimum file: it has no 'x' of field values ('quadsym optimize' writes one)"
        )
    if set(fields) != set(names):
        raise ValueError(
            f"the optimum in {path} varies {', '.join(fields) or 'nothing'} and the sweep {', '.join(names)}: "
            "it can be marked only on a sweep over the same fields"
        )
    return record


def _unit(name: str) -> str:
    unit = FIELD_AND_SCALAR_UNITS.get(name)
    return f" {unit}" if unit else ""


def _optimum_text(record: dict) -> str:
    """'optimum: max v_max = 0.2258 m/s', for the legend."""
    objective, value = str(record.get("objective", "")), record.get("value")
    sense = {"maximize": "max ", "minimize": "min "}.get(record.get("sense"), "")
    shown = f" = {value:.4g}{_unit(objective)}" if isinstance(value, (int, float)) else ""
    return f"optimum: {sense}{objective}{shown}"


def run(args):
    from quadsym.present import plots

    saved = read_sweep(args.sweep_file)
    known = ", ".join(saved.scalars)

    def scalar(option: str, name: str) -> str:
        if name not in saved.scalars:
            raise ValueError(f"{option} {short(name)} is not a plottable scalar of {args.sweep_file}; known: {known}")
        return name

    def limit(name: str, text: str) -> float:
        scalar("--contour", name)
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise ValueError(f"--contour {name} expects a finite number as its limit, got {short(text)}")
        return value

    shown = scalar("--scalar", args.scalar)
    limits = options.pairs(args.contour, "--contour", limit)
    values = np.where(saved.valid, saved.scalars[shown], np.nan)
    if np.isnan(values).all():  # an infinite value (an unbounded friction ratio) is drawn
        raise ValueError(f"{args.sweep_file} holds no possible case with a finite {shown}; nothing to plot")
    names = list(saved.axes)
    laws = [name for name in names if saved.axes[name].dtype == object]
    if limits and laws:
        raise ValueError(f"--contour needs numeric grid fields; {', '.join(laws)} is a swing law, not a number")
    summary = [f"replotted {shown} over {', '.join(names)} ({saved.valid.size} cases) from {args.sweep_file}"]
    contours = []
    for name, value in limits.items():
        masked = np.where(saved.valid, saved.scalars[name], np.nan)
        contours.append((masked, value, f"{name} = {value:g}{_unit(name)}"))
        if not plots.limit_line_drawn(masked, value):
            summary.append(f"no line for --contour {name}={value:g}: the sweep's values do not cross it")
    optimum = None
    if args.optimum is not None:
        record = read_optimum(args.optimum, names)
        scalars = record.get("scalars")
        at = scalars.get(shown) if isinstance(scalars, dict) else None
        at = record.get("value") if at is None and record.get("objective") == shown else at
        optimum = (record["x"], float(at) if isinstance(at, (int, float)) else math.nan, _optimum_text(record))
        summary.append(f"marked the optimum at {', '.join(f'{n} = {v:.6g}' for n, v in record['x'].items())}")
    label = SWEEP_LABELS[shown]
    subtitle = subtitle_from_metadata(saved.metadata, names)
    figure = plots.sweep_figure(saved, shown, label, subtitle, FIELD_AND_SCALAR_UNITS, contours, optimum)
    outputs = Outputs()
    outputs.add_figure(figure, f"sweep_{shown}", not args.no_title)
    return outputs, summary
