"""Figures: the paper's Figs 7-10, limit speed, margin curve, sweeps (matplotlib, Agg)."""

from __future__ import annotations

import io
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import ScalarFormatter  # noqa: E402

from quadsym.model.gait import SWING_LEG  # noqa: E402
from quadsym.model.quantities import FORCES  # noqa: E402
from quadsym.model.robot import LEGS  # noqa: E402
from quadsym.present.curves import PeriodCurves  # noqa: E402

plt.rcParams.update({"svg.hashsalt": "quadsym", "figure.dpi": 100, "font.size": 10})
LEG_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e")
LEG_STYLES = ("-", "--", "-", "--")
# Decreasing widths: equal curves (the double-support pair's thrusts) stay visible.
LEG_WIDTHS = (3.0, 2.4, 1.5, 1.2)
# Jump markers: a shape per leg, so that two legs swapping values stay distinguishable.
LEG_MARKERS = ("o", "s", "^", "D")
LEG_MARKER_SIZES = (7.5, 6.5, 5.5, 4.5)

# Quantity -> (file stem, title); the axis label comes from the quantities table.
_PAPER_TITLES = {
    "N": ("figure7_normal_forces", "Fig. 7  Normal forces $N$"),
    "F": ("figure8_friction", "Fig. 8  Friction forces $F$"),
    "F_D": ("figure9_horizontal_thrust", "Fig. 9  Horizontal thrusts $F_D$ (equal on the double-support side)"),
    "F_A": ("figure10_vertical_thrust", "Fig. 10  Vertical thrusts $F_A$"),
}
PAPER_FIGURES = {q.name: (*_PAPER_TITLES[q.name], f"{q.math} [{q.unit}]") for q in FORCES}


def jump_legend() -> list:
    """Legend handles that say what the open and filled jump markers mean."""
    shape = dict(marker="o", linestyle="none", markeredgecolor="0.3")
    return [
        Line2D([], [], markerfacecolor="white", label="open: just before a jump", **shape),
        Line2D([], [], markerfacecolor="0.3", label="filled: just after", **shape),
    ]


# Average character width of the title font in ems (DejaVu Sans runs about 0.52 in
# a subtitle): a little more, so that a wrapped title fits.
CHARACTER_WIDTH = 0.55
# The optimum's marker in a sweep figure.
OPTIMUM_COLOUR = "#ff7f0e"


def fitted(text: str, figure, fontsize: float, share: float = 0.85) -> str:
    """``text`` with each line broken to fit ``share`` of the figure's width: after a
    comma where it can (a subtitle lists its items so), else at spaces."""
    width = max(20, int(share * figure.get_figwidth() * 72 / (CHARACTER_WIDTH * fontsize)))
    lines = []
    for line in text.split("\n"):
        current = ""
        for item in line.split(", "):
            joined = f"{current}, {item}" if current else item
            if current and len(joined) > width:
                lines.append(current + ",")
                current = item
            else:
                current = joined
        lines.append(current)
    return "\n".join(textwrap.fill(line, width, break_long_words=False, break_on_hyphens=False) for line in lines)


def _title(axes, heading: str, subtitle: str = "", fontsize: float = 10, **options) -> None:
    """An axes title, the subtitle on its own line(s), wrapped to fit the figure."""
    text = heading + (f"\n{subtitle}" if subtitle else "")
    axes.set_title(fitted(text, axes.figure, fontsize), fontsize=fontsize, **options)


def plain_formatter(levels):
    """Numbers in plain decimals (no exponent), with the fewest decimals that give
    ``levels`` exactly (to a millionth of their spacing)."""
    levels = np.asarray(levels, dtype=float)
    spacing = np.diff(np.sort(levels)).min() if levels.size > 1 else abs(levels[0]) if levels.size else 1.0
    tolerance = 1e-6 * (spacing or 1.0)
    decimals = next((d for d in range(16) if np.all(np.abs(np.round(levels, d) - levels) <= tolerance)), 15)
    return lambda value: f"{round(float(value), decimals) + 0.0:.{decimals}f}"  # + 0.0: no "-0"


def _plain_ticks(axis) -> None:
    """Tick labels without an offset ("+1.1e3") or a power of ten ("1e-3")."""
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def figure_files(figure, stem: str, title: bool = True) -> dict[str, bytes]:
    """PNG and SVG bytes of a figure (no timestamps in the SVG); ``title=False`` drops
    the titles (for a paper, whose caption says it)."""
    if not title:
        if figure._suptitle is not None:
            figure._suptitle.set_text("")
        for axes in figure.axes:
            axes.set_title("")
    files = {}
    for extension, options in (("png", {"dpi": 150}), ("svg", {"metadata": {"Date": None}})):
        buffer = io.BytesIO()
        figure.savefig(buffer, format=extension, bbox_inches="tight", **options)
        files[f"{stem}.{extension}"] = buffer.getvalue()
    plt.close(figure)
    return files


def _phase_axis(axes, T: float, label_swing: bool = True, boundaries=None, swing_legs=SWING_LEG) -> None:
    """Phase boundaries as dotted lines, ticks at 0, tau/4, ..., tau and the swing leg per phase.

    ``boundaries`` (five times) replaces k T for phases of unequal length.
    """
    ticks = [k * T for k in range(5)] if boundaries is None else list(boundaries)
    axes.set_xticks(ticks, [f"{t:.3g}" for t in ticks])
    axes.set_xlim(ticks[0], ticks[-1])
    for t in ticks:
        axes.axvline(t, color="0.6", linestyle=":", linewidth=0.8, zorder=0)
    top = axes.secondary_xaxis("top")
    top.set_xticks(
        ticks, ["t0", "t1", "t2", "t3", "t4"] if boundaries is not None else ["0", "τ/4", "τ/2", "3τ/4", "τ"]
    )
    if label_swing:
        for phase in range(4):
            swing = LEGS[swing_legs[phase]]
            axes.text(
                0.5 * (ticks[phase] + ticks[phase + 1]),
                1.0,
                f"{swing} swings",
                transform=axes.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=8,
                color="0.35",
            )
    axes.set_xlabel("t [s]")


def _draw_curves(axes, curves: PeriodCurves, quantity: str) -> None:
    """A leg's curve per phase, blank where the leg swings (for the ground forces),
    and at every phase boundary where the value jumps an open marker at the value
    before, a filled one at the value after (a shape per leg), joined by a thin
    dotted line.  True when a jump was marked (``jump_legend`` says what the markers mean)."""
    marked, jumps = False, curves.jumps(quantity)
    for leg in range(4):
        style = dict(color=LEG_COLOURS[leg], linestyle=LEG_STYLES[leg], linewidth=LEG_WIDTHS[leg])
        for k in range(4):
            axes.plot(curves.t[k], curves.drawn(quantity, k)[leg], label=LEGS[leg] if k == 0 else None, **style)
        for jump_leg, before_phase, before, after in jumps:
            if jump_leg != leg:
                continue
            marked = True
            t = curves.t[before_phase][-1]
            colour = LEG_COLOURS[leg]
            axes.plot([t, t], [np.nan_to_num(before), np.nan_to_num(after)], color=colour, linestyle=":", linewidth=0.9)
            marker = dict(marker=LEG_MARKERS[leg], markersize=LEG_MARKER_SIZES[leg], linestyle="none", zorder=5)
            if np.isfinite(before):
                axes.plot(t, before, markerfacecolor="white", markeredgecolor=colour, **marker)
            if np.isfinite(after):
                axes.plot(t, after, color=colour, **marker)
    return marked


def startup_figure(curves: PeriodCurves, speed: float, acceleration: float):
    """The body speed and the four forces of a start-up from rest."""
    boundaries = [t[0] for t in curves.t] + [curves.t[-1][-1]]
    figure = plt.figure(figsize=(11, 9), layout="constrained")
    grid = figure.add_gridspec(3, 2, height_ratios=(0.6, 1, 1))
    speed_axes = figure.add_subplot(grid[0, :])
    times = np.linspace(boundaries[0], boundaries[-1], 200)
    speed_axes.plot(times, acceleration * times, color="0.2", linewidth=1.6)
    speed_axes.set_ylabel("body speed $v$ [m/s]")
    _phase_axis(speed_axes, curves.T, label_swing=False, boundaries=boundaries)
    speed_axes.grid(True, axis="y", color="0.9")
    panels = [figure.add_subplot(grid[1 + i // 2, i % 2], sharex=speed_axes) for i in range(4)]
    marked = False
    for axes, quantity in zip(panels, ("N", "F", "F_D", "F_A")):
        marked = _draw_curves(axes, curves, quantity) or marked
        axes.axhline(0.0, color="0.2", linewidth=0.6)
        _phase_axis(axes, curves.T, label_swing=False, boundaries=boundaries)
        axes.set_ylabel(PAPER_FIGURES[quantity][2])
        axes.grid(True, axis="y", color="0.9")
    figure.suptitle(f"Start-up from rest to {speed} m/s in one gait cycle ($a$ = {acceleration:.4g} m/s²)")
    handles = panels[0].get_legend_handles_labels()[0] + (jump_legend() if marked else [])
    figure.legend(handles=handles, ncol=len(handles), fontsize=9, frameon=False, loc="outside lower center")
    return figure


def force_figure(curves: PeriodCurves, quantity: str, subtitle: str = ""):
    stem, heading, ylabel = PAPER_FIGURES[quantity]
    figure, axes = plt.subplots(figsize=(8, 4.6), layout="constrained")
    marked = _draw_curves(axes, curves, quantity)
    axes.axhline(0.0, color="0.2", linewidth=0.6)
    _phase_axis(axes, curves.T, swing_legs=curves.swing_legs)
    axes.set_ylabel(ylabel)
    _title(axes, heading, subtitle, pad=22)
    handles = axes.get_legend_handles_labels()[0] + (jump_legend() if marked else [])
    axes.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=9, frameon=False)
    axes.grid(True, axis="y", color="0.9")
    return figure


def limit_speed_figure(table: dict, paper_speed: float = 0.128, subtitle: str = "paper's robot"):
    """table: swing z-law -> (clearances [m], limit speeds [m/s])."""
    figure, axes = plt.subplots(figsize=(6.5, 4), layout="constrained")
    for (law, (clearances, speeds)), colour in zip(table.items(), ("#1f77b4", "#d62728")):
        clearances, speeds = np.asarray(clearances) * 100, np.asarray(speeds, dtype=float)
        # Do not draw a line across a drop to zero: the limit jumps there, it does not slide.
        drops = np.flatnonzero((speeds[:-1] > 0) & (speeds[1:] == 0))
        x, y = np.insert(clearances, drops + 1, np.nan), np.insert(speeds, drops + 1, np.nan)
        axes.plot(x, y, "o-", color=colour, label=f"{law} swing z-law", markersize=4)
        if np.all(speeds[clearances > 0] == 0) and np.any(clearances > 0):
            axes.annotate(
                f"{law}: v_max = 0 for every H > 0",
                (clearances[clearances > 0][0], 0.0),
                xytext=(10, 12),
                textcoords="offset points",
                color=colour,
                fontsize=9,
            )
    axes.axhline(paper_speed, color="0.3", linestyle="--", linewidth=1, label=f"paper: {paper_speed} m/s")
    axes.set_xlabel("foot clearance H [cm]")
    axes.set_ylabel("limit speed v_max [m/s]")
    _title(axes, f"Limit speed of tripod walking ({subtitle})")
    axes.set_ylim(bottom=0)
    axes.grid(True, color="0.9")
    axes.legend(frameon=False)
    return figure


def terrain_figure(mus, slopes: dict, duties, speeds, subtitle: str = "", on_slopes=None):
    """Left: the limit slope [deg] against mu, a line per duty factor (uphill solid,
    downhill dashed, as its steepness); middle, with ``on_slopes`` = (slopes [deg],
    duty -> limit speeds, mu): the limit speed against the slope at that mu, a line per
    duty factor; right: the limit speed against the duty factor on flat ground."""
    count = 2 if on_slopes is None else 3
    figure, panels = plt.subplots(1, count, figsize=(5.5 * count, 4.2), layout="constrained")
    left, right = panels[0], panels[-1]
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, max(1, len({duty for duty, _ in slopes}))))
    colour_of = {duty: colours[index] for index, duty in enumerate(dict.fromkeys(duty for duty, _ in slopes))}
    for (duty, direction), degrees in slopes.items():
        style = "-" if direction == "up" else "--"
        left.plot(
            mus,
            np.abs(degrees),
            style,
            marker="o",
            markersize=3,
            color=colour_of[duty],
            label=f"duty {duty:g}, {direction}",
        )
    left.plot(mus, np.degrees(np.arctan(mus)), ":", color="0.5", label="statics bound atan(mu)")
    left.set_xlabel("friction coefficient mu")
    left.set_ylabel("steepest slope [deg]")
    left.set_ylim(bottom=0)
    left.grid(True, color="0.9")
    left.legend(frameon=False, fontsize=8)
    _title(left, "Limit slope against friction")
    if on_slopes is not None:
        degrees, curves, mu = on_slopes
        middle = panels[1]
        for duty, curve in curves.items():
            colour = colour_of.get(duty, "#1f77b4")
            middle.plot(degrees, curve, "o-", markersize=3, color=colour, label=f"duty {duty:g}")
        middle.set_xlabel("slope [deg] (> 0 uphill)")
        middle.set_ylabel("limit speed v_max [m/s]")
        middle.set_ylim(bottom=0)
        middle.grid(True, color="0.9")
        middle.legend(frameon=False, fontsize=8)
        _title(middle, f"Limit speed against the slope, mu = {mu:g}")
    right.plot(duties, speeds, "o-", color="#1f77b4", markersize=4)
    right.set_xlabel("duty factor beta")
    right.set_ylabel("limit speed v_max [m/s]")
    right.set_ylim(bottom=0)
    right.grid(True, color="0.9")
    _title(right, "Limit speed on flat ground against the duty factor")
    if subtitle:
        figure.suptitle(fitted(subtitle, figure, 9), fontsize=9)
    return figure


def margin_figure(t: np.ndarray, margin: np.ndarray, T: float, v: float, limiting: str):
    figure, axes = plt.subplots(figsize=(8, 3.6), layout="constrained")
    axes.plot(t, margin, color="#1f77b4", linewidth=1.5)
    axes.axhline(0.0, color="#d62728", linewidth=0.8)
    _phase_axis(axes, T)
    axes.set_ylabel("min over support feet of N [N]")
    _title(axes, f"Normal-force margin at the limit speed v = {v:.4g} m/s ({limiting})", pad=22)
    axes.grid(True, axis="y", color="0.9")
    return figure


def _sweep_axis(result, name: str):
    """Positions of an axis's values, and tick labels for a categorical axis (one whose
    values are names, such as a swing law, rather than numbers; None for a numeric one)."""
    values = result.axes[name]
    if categorical(values):
        from quadsym.model.swing import swing_z_label

        return np.arange(values.size, dtype=float), [swing_z_label(v) for v in values]
    return np.asarray(values, dtype=float), None


def categorical(values) -> bool:
    """Whether a sweep axis holds names (or coefficient lists), not numbers."""
    return np.asarray(values).dtype.kind not in "iuf"


def limit_line_drawn(values: np.ndarray, limit: float) -> bool:
    """Whether ``sweep_figure`` draws a line where ``values`` (the grid's shape, NaN
    where impossible) cross ``limit``: along one field, two neighbouring cases lie on
    either side; over two fields, cases lie on both sides, on a grid of at least 2 x 2."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        return crossings(np.arange(values.size, dtype=float), values, limit).size > 0
    finite = values[np.isfinite(values)]
    return min(values.shape) > 1 and finite.size > 1 and bool(finite.min() < limit < finite.max())


def crossings(x: np.ndarray, values: np.ndarray, limit: float) -> np.ndarray:
    """Where the line through (x, values) crosses ``limit`` (linear between neighbours, NaN gaps left out)."""
    below = values - limit
    ends = np.flatnonzero(np.isfinite(below[:-1]) & np.isfinite(below[1:]) & (below[:-1] * below[1:] <= 0))
    ends = ends[below[ends] != below[ends + 1]]
    return np.unique(x[ends] + below[ends] / (below[ends] - below[ends + 1]) * (x[ends + 1] - x[ends]))


# Constraint lines of a sweep figure, one colour each.
LIMIT_COLOURS = ("#d62728", "#e377c2", "#8c564b", "#17becf")
# Cases whose scalar is infinite (a friction ratio at an unloaded foot): beside the colour scale.
UNBOUNDED_COLOUR = "#ff00ff"
# A heat map over a categorical field writes its number in each cell, up to this many cells.
LABELLED_CELLS = 48


def sweep_figure(
    result, scalar: str, label: str, subtitle: str = "", units: dict | None = None, contours=(), optimum=None
):
    """A line (one field) or a heat map (two fields) of ``scalar``: over two numeric
    fields with contour lines; over a categorical field (a swing law) one cell per
    category, labelled with its name, and no contour interpolated between names.
    An infinite value is a cell (or a marker at the top edge) in UNBOUNDED_COLOUR.

    ``result`` holds ``axes`` (field -> values), ``valid`` and the scalar, each of the
    grid's shape (a SweepResult, or a sweep read back from its file).  ``contours``:
    (values of the grid's shape, limit, text) per constraint, a dashed line where the
    values cross the limit (numeric fields only); ``optimum``: (field -> value, the scalar's value there, text),
    marked with a star.
    """
    units = units or {}
    names = list(result.axes)
    named = [name for name in names if categorical(result.axes[name])]
    if contours and named:
        raise ValueError(f"constraint lines need numeric grid fields; {', '.join(named)} holds names, not numbers")
    axis_label = {name: f"{name} [{units[name]}]" if units.get(name) else name for name in names}
    values = np.where(result.valid, getattr(result, scalar).astype(float), np.nan)
    figure, axes = plt.subplots(figsize=(6.5, 4.4 if len(names) == 1 else 5.2), layout="constrained")
    if len(names) == 1:
        x = _sweep_line(axes, result, names[0], values)
        axes.set_ylabel(label)
        axes.set_xlabel(axis_label[names[0]])
    else:
        x, y = _sweep_map(figure, axes, result, names, values, label)
        axes.set_xlabel(axis_label[names[1]])
        axes.set_ylabel(axis_label[names[0]])
    handles = []
    if np.isposinf(values).any():
        shape = dict(marker="s", markersize=9, linestyle="none", color=UNBOUNDED_COLOUR)
        handles.append(Line2D([], [], label=f"{label}: unbounded", **shape))
    for (limit_values, limit, text), colour in zip(contours, LIMIT_COLOURS * len(contours)):
        style = dict(color=colour, linestyle="--", linewidth=1.6)
        if len(names) == 1:
            for position in crossings(x, np.asarray(limit_values, dtype=float), limit):
                axes.axvline(position, **style)
        elif limit_line_drawn(limit_values, limit):
            axes.contour(x, y, limit_values, levels=[limit], colors=colour, linestyles="--", linewidths=1.6)
        handles.append(Line2D([], [], label=text, **style))
    if optimum is not None:
        position, value, text = optimum
        where = (position[names[0]], value) if len(names) == 1 else (position[names[1]], position[names[0]])
        star = dict(marker="*", markersize=16, color=OPTIMUM_COLOUR, markeredgecolor="black", linestyle="none")
        axes.plot(*where, zorder=6, **star)
        handles.append(Line2D([], [], label=text, **star))
    if handles:
        figure.legend(handles=handles, loc="outside lower center", ncol=min(2, len(handles)), fontsize=8, frameon=False)
    _title(axes, f"{label} over the sweep", subtitle)
    return figure


def _sweep_line(axes, result, name: str, values: np.ndarray):
    """One field: the scalar against it (points alone on a categorical axis); an
    infinite value is a marker at the top edge."""
    x, labels = _sweep_axis(result, name)
    axes.plot(x, np.where(np.isfinite(values), values, np.nan), "o" if labels else "o-", markersize=4)
    unbounded = np.isposinf(values)
    if unbounded.any():
        top = axes.get_xaxis_transform()
        axes.plot(x[unbounded], np.full(unbounded.sum(), 0.97), "s", color=UNBOUNDED_COLOUR, transform=top)
    _plain_ticks(axes.yaxis)
    if labels:
        axes.set_xticks(x, labels)
        axes.set_xlim(-0.5, x.size - 0.5)
    else:
        _plain_ticks(axes.xaxis)
    axes.grid(True, color="0.9")
    return x


def _sweep_map(figure, axes, result, names: list, values: np.ndarray, label: str):
    """Two fields: a heat map, the second field along x.  Over two numeric fields,
    contour lines labelled in plain numbers; over a categorical one, a cell per category
    (named on its axis) and, when there are few cells, each cell's number in it."""
    (x, x_labels), (y, y_labels) = _sweep_axis(result, names[1]), _sweep_axis(result, names[0])
    finite = np.where(np.isfinite(values), values, np.nan)
    image = axes.pcolormesh(x, y, finite, shading="nearest", cmap="viridis")
    unbounded = np.isposinf(values)
    if unbounded.any():
        colour = matplotlib.colors.ListedColormap([UNBOUNDED_COLOUR])
        axes.pcolormesh(x, y, np.where(unbounded, 1.0, np.nan), shading="nearest", cmap=colour)
    colorbar = figure.colorbar(image, ax=axes, label=label)
    _plain_ticks(colorbar.ax.yaxis)
    named = bool(x_labels or y_labels)
    if named:
        if values.size <= LABELLED_CELLS:
            _cell_numbers(axes, image, x, y, values)
    elif min(values.shape) > 1 and np.isfinite(values).sum() > 3 and np.nanmax(finite) > np.nanmin(finite):
        lines = axes.contour(x, y, finite, levels=6, colors="white", linewidths=0.8)
        axes.clabel(lines, fontsize=7, fmt=plain_formatter(lines.levels))
    for axis, labels, positions in ((axes.xaxis, x_labels, x), (axes.yaxis, y_labels, y)):
        if labels:
            axis.set_ticks(positions, labels)
            axis.set_tick_params(which="minor", length=0)
        else:
            _plain_ticks(axis)
    return x, y


def _cell_numbers(axes, image, x: np.ndarray, y: np.ndarray, values: np.ndarray) -> None:
    """Each finite cell's value written in it, dark on light colours, light on dark."""
    for (row, column), value in np.ndenumerate(values):
        if not np.isfinite(value):
            continue
        dark = image.norm(value) < 0.6  # viridis is dark below about 0.6
        colour = "white" if dark else "black"
        axes.text(x[column], y[row], f"{value:.4g}", ha="center", va="center", fontsize=7, color=colour)


# A limit speed up to this many times the fastest speed plotted is drawn (the axis reaches it).
LIMIT_REACH = 1.5


def energy_figure(speeds: np.ndarray, curves: dict, limits: dict, subtitle: str):
    """Cost of transport and peak motor power against speed, a line per pair of swing
    laws: solid up to the pair's limit speed, dashed above it (a foot loses its load
    there), and the limit speed a dotted line of the same colour; the speed axis
    reaches every limit line drawn, and the legend gives each pair's limit speed."""
    figure, (cost, power) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    colours = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e")
    order = np.argsort(speeds, kind="stable")
    speeds, drawn = np.asarray(speeds, dtype=float)[order], []
    for (label, (cot, peak)), colour in zip(curves.items(), colours):
        limit = limits[label]
        shown = 0.0 < limit < np.inf and limit <= LIMIT_REACH * speeds.max()
        for axes, values in ((cost, cot), (power, peak)):
            _below_and_above(axes, speeds, np.asarray(values, dtype=float)[order], limit, colour)
            if shown:
                axes.axvline(limit, color=colour, linestyle=":", linewidth=1.2)
        drawn += [limit] if shown else []
        beyond = "" if shown or limit <= 0.0 else ", beyond the plot"
        power.plot([], [], "o-", color=colour, markersize=3, label=f"{label} (v_max {limit:.3g} m/s{beyond})")
    power.plot([], [], "--", color="0.4", linewidth=1.0, label="above the limit speed")
    power.plot([], [], ":", color="0.4", linewidth=1.2, label="limit speed v_max")
    low, high = float(speeds.min()), float(max([speeds.max(), *drawn]))
    margin = 0.03 * (high - low) if high > low else 0.05 * high
    cost.set_ylabel("cost of transport [-]")
    power.set_ylabel("peak motor power [W]")
    for axes in (cost, power):
        axes.set_xlabel("body speed $v$ [m/s]")
        axes.set_xlim(low - margin, high + margin)
        axes.grid(True, color="0.9")
        axes.set_ylim(bottom=0)
        _plain_ticks(axes.yaxis)
    power.legend(frameon=False, fontsize=8, title="swing laws", title_fontsize=9)
    figure.suptitle(fitted(f"Motor energy against speed ({subtitle})", figure, 11, share=0.95), fontsize=11)
    return figure


def _below_and_above(axes, speeds: np.ndarray, values: np.ndarray, limit: float, colour: str) -> None:
    """A curve over increasing speeds, solid up to ``limit``, dashed and thinner above
    it (from the last solid point on)."""
    solid = int(np.count_nonzero(speeds <= limit))
    if solid:
        axes.plot(speeds[:solid], values[:solid], "o-", color=colour, markersize=3)
    if solid < speeds.size:
        dashed = slice(max(solid - 1, 0), None)
        axes.plot(speeds[dashed], values[dashed], "o--", color=colour, markersize=2.5, linewidth=1.0)


def convergence_figure(history: np.ndarray, label: str, sense: str, subtitle: str = "", polished: bool = True):
    """The best feasible objective after each generation (and after the polish)."""
    figure, axes = plt.subplots(figsize=(6.5, 4), layout="constrained")
    generations = history[:-1] if polished else history
    axes.plot(np.arange(1, generations.size + 1), generations, "-", color="C0", label="differential evolution")
    if polished:
        axes.plot([generations.size + 1], history[-1:], "o", color="C3", label="after the local polish")
    axes.set_xlabel("generation")
    axes.set_ylabel(f"best feasible {label}")
    axes.grid(True, color="0.9")
    axes.legend(loc="lower right" if sense == "maximize" else "upper right", fontsize=8)
    _title(axes, f"Convergence: {sense} {label}", subtitle)
    return figure


def crossing_figure(result, subtitle: str = ""):
    """A crossing of stepped ground: the treads, the footholds and the body's height
    against the body's world position (top), and each leg's N and F_A over it."""
    gait = result.gait
    X_C = gait.v * result.t
    figure, (ground_axes, normal_axes, thrust_axes) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    span = np.linspace(X_C.min() - 1.0, X_C.max() + 1.5, 4001)
    ground_axes.step(span, gait.ground.tread_height(span), where="post", color="0.3", label="treads")
    ground_axes.plot(X_C, result.body_height, color="C7", label="body height z_b")
    for leg, name in enumerate(LEGS):
        stances = [stance for stance in result.footholds if stance.leg == name]
        ground_axes.plot(
            [s.X for s in stances], [s.Z for s in stances], "x", color=f"C{leg}", label=f"{name} footholds"
        )
        down = np.where(result.support[leg], result.N[leg], np.nan)
        normal_axes.plot(X_C, down, color=f"C{leg}", label=name)
        thrust_axes.plot(X_C, result.F_A[leg], color=f"C{leg}", label=name)
    ground_axes.set_ylabel("height [m]")
    ground_axes.legend(fontsize=7, ncol=3)
    normal_axes.set_ylabel("N [N]")
    normal_axes.axhline(0.0, color="0.6", linewidth=0.8)
    normal_axes.legend(fontsize=7, ncol=4)
    thrust_axes.set_ylabel("F_A [N]")
    thrust_axes.set_xlabel("body position X_C [m] (world frame; feet and treads at their own X)")
    _title(ground_axes, "crossing of stepped ground", subtitle)
    figure.tight_layout()
    return figure


def limit_step_figure(speeds, heights: dict, subtitle: str = ""):
    """The highest single step up and down against speed."""
    figure, axes = plt.subplots(figsize=(7, 4.5))
    for direction, marker in (("up", "o"), ("down", "v")):
        values = np.asarray(heights[direction], dtype=float) * 100.0
        axes.plot(speeds, np.where(np.isfinite(values), values, np.nan), marker=marker, label=f"step {direction}")
    axes.set_xlabel("v [m/s]")
    axes.set_ylabel("highest step [cm]")
    axes.set_ylim(bottom=0.0)
    axes.legend()
    _title(axes, "highest single step the gait crosses", subtitle)
    figure.tight_layout()
    return figure
