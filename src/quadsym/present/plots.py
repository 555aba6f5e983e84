"""Figures: the paper's Figs 7-10, limit speed, margin curve, sweeps (matplotlib, Agg)."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quadsym.model.gait import SWING_PHASE  # noqa: E402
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


def _phase_axis(axes, T: float, label_swing: bool = True, boundaries=None) -> None:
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
            swing = LEGS[SWING_PHASE.index(phase)]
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


# Quantities that vanish on a swing leg (no ground contact): drawn only during support.
CONTACT_QUANTITIES = ("N", "F")


def _draw_curves(axes, curves: PeriodCurves, quantity: str) -> None:
    """A leg's curve per phase, blank where the leg swings (for the ground forces),
    and at every phase boundary where the value jumps an open marker at the value
    before, a filled one at the value after (a shape per leg), joined by a thin
    dotted line."""
    for leg in range(4):
        style = dict(color=LEG_COLOURS[leg], linestyle=LEG_STYLES[leg], linewidth=LEG_WIDTHS[leg])
        for k in range(4):
            values = curves.values[quantity][k][leg]
            if quantity in CONTACT_QUANTITIES:
                values = np.where(curves.support[k][leg], values, np.nan)
            axes.plot(curves.t[k], values, label=LEGS[leg] if k == 0 else None, **style)
        scale = max(1e-9, float(np.nanmax(np.abs(np.concatenate(curves.values[quantity], axis=1)))))
        for k in range(1, 5):
            before_phase, after_phase = (k - 1) % 4, k % 4
            if k == 4 and not curves.periodic:
                continue  # an accelerating gait does not wrap around
            before = curves.values[quantity][before_phase][leg, -1]
            after = curves.values[quantity][after_phase][leg, 0]
            if quantity in CONTACT_QUANTITIES:
                before = before if curves.support[before_phase][leg, -1] else np.nan
                after = after if curves.support[after_phase][leg, 0] else np.nan
            if not abs(np.nan_to_num(after) - np.nan_to_num(before)) > 1e-3 * scale:
                continue
            t = curves.t[before_phase][-1]
            colour = LEG_COLOURS[leg]
            axes.plot([t, t], [np.nan_to_num(before), np.nan_to_num(after)], color=colour, linestyle=":", linewidth=0.9)
            marker = dict(marker=LEG_MARKERS[leg], markersize=LEG_MARKER_SIZES[leg], linestyle="none", zorder=5)
            if np.isfinite(before):
                axes.plot(t, before, markerfacecolor="white", markeredgecolor=colour, **marker)
            if np.isfinite(after):
                axes.plot(t, after, color=colour, **marker)


def startup_figure(curves: PeriodCurves, speed: float, acceleration: float):
    """The body speed and the four forces of a start-up from rest."""
    boundaries = [t[0] for t in curves.t] + [curves.t[-1][-1]]
    figure = plt.figure(figsize=(11, 9))
    grid = figure.add_gridspec(3, 2, height_ratios=(0.6, 1, 1))
    speed_axes = figure.add_subplot(grid[0, :])
    times = np.linspace(boundaries[0], boundaries[-1], 200)
    speed_axes.plot(times, acceleration * times, color="0.2", linewidth=1.6)
    speed_axes.set_ylabel("body speed $v$ [m/s]")
    _phase_axis(speed_axes, curves.T, label_swing=False, boundaries=boundaries)
    speed_axes.grid(True, axis="y", color="0.9")
    panels = [figure.add_subplot(grid[1 + i // 2, i % 2], sharex=speed_axes) for i in range(4)]
    for axes, quantity in zip(panels, ("N", "F", "F_D", "F_A")):
        _draw_curves(axes, curves, quantity)
        axes.axhline(0.0, color="0.2", linewidth=0.6)
        _phase_axis(axes, curves.T, label_swing=False, boundaries=boundaries)
        axes.set_ylabel(PAPER_FIGURES[quantity][2])
        axes.grid(True, axis="y", color="0.9")
    figure.suptitle(f"Start-up from rest to {speed} m/s in one gait cycle ($a$ = {acceleration:.4g} m/s²)")
    figure.tight_layout(rect=(0, 0.04, 1, 1))
    handles, labels = panels[0].get_legend_handles_labels()
    figure.legend(handles, labels, ncol=4, fontsize=9, frameon=False, loc="lower center")
    return figure


def force_figure(curves: PeriodCurves, quantity: str, subtitle: str = ""):
    stem, heading, ylabel = PAPER_FIGURES[quantity]
    figure, axes = plt.subplots(figsize=(8, 4.2))
    _draw_curves(axes, curves, quantity)
    axes.axhline(0.0, color="0.2", linewidth=0.6)
    _phase_axis(axes, curves.T)
    axes.set_ylabel(ylabel)
    axes.set_title(heading + (f"\n{subtitle}" if subtitle else ""), fontsize=10, pad=22)
    axes.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=9, frameon=False)
    axes.grid(True, axis="y", color="0.9")
    return figure


def limit_speed_figure(table: dict, paper_speed: float = 0.128, subtitle: str = "paper's robot"):
    """table: swing z-law -> (clearances [m], limit speeds [m/s])."""
    figure, axes = plt.subplots(figsize=(6.5, 4))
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
    axes.set_title(f"Limit speed of tripod walking ({subtitle})", fontsize=10)
    axes.set_ylim(bottom=0)
    axes.grid(True, color="0.9")
    axes.legend(frameon=False)
    return figure


def margin_figure(t: np.ndarray, margin: np.ndarray, T: float, v: float, limiting: str):
    figure, axes = plt.subplots(figsize=(8, 3.6))
    axes.plot(t, margin, color="#1f77b4", linewidth=1.5)
    axes.axhline(0.0, color="#d62728", linewidth=0.8)
    _phase_axis(axes, T)
    axes.set_ylabel("min over support feet of N [N]")
    axes.set_title(f"Normal-force margin at the limit speed v = {v:.4g} m/s ({limiting})", fontsize=10, pad=22)
    axes.grid(True, axis="y", color="0.9")
    return figure


def _sweep_axis(result, name: str):
    """Positions of an axis's values, and tick labels for a law axis (categorical)."""
    values = result.axes[name]
    if values.dtype == object:
        from quadsym.model.swing import swing_z_label

        return np.arange(values.size, dtype=float), [swing_z_label(v) for v in values]
    return np.asarray(values, dtype=float), None


def sweep_figure(result, scalar: str, label: str, subtitle: str = "", units: dict | None = None):
    """A line (one field) or a heat map with contour lines (two fields)."""
    units = units or {}
    names = list(result.axes)
    axis_label = {name: f"{name} [{units[name]}]" if units.get(name) else name for name in names}
    values = np.where(result.valid, getattr(result, scalar).astype(float), np.nan)
    if len(names) == 1:
        figure, axes = plt.subplots(figsize=(6.5, 4))
        x, labels = _sweep_axis(result, names[0])
        axes.plot(x, values, "o" if labels else "o-", markersize=4)
        if labels:
            axes.set_xticks(x, labels)
        axes.set_xlabel(axis_label[names[0]])
        axes.set_ylabel(label)
        axes.grid(True, color="0.9")
    else:
        figure, axes = plt.subplots(figsize=(6.5, 4.8))
        (x, x_labels), (y, y_labels) = _sweep_axis(result, names[1]), _sweep_axis(result, names[0])
        image = axes.pcolormesh(x, y, values, shading="nearest", cmap="viridis")
        figure.colorbar(image, ax=axes, label=label)
        if (
            values.shape[0] > 1
            and values.shape[1] > 1
            and np.isfinite(values).sum() > 3
            and np.nanmax(values) > np.nanmin(values)
        ):
            lines = axes.contour(x, y, values, levels=6, colors="white", linewidths=0.8)
            axes.clabel(lines, fontsize=7, fmt="%.3g")
        if x_labels:
            axes.set_xticks(x, x_labels)
        if y_labels:
            axes.set_yticks(y, y_labels)
        axes.set_xlabel(axis_label[names[1]])
        axes.set_ylabel(axis_label[names[0]])
    axes.set_title(f"{label} over the sweep" + (f"\n{subtitle}" if subtitle else ""), fontsize=10)
    return figure


def energy_figure(speeds: np.ndarray, curves: dict, limits: dict, subtitle: str):
    """Cost of transport and peak motor power against speed, a line per pair of swing
    laws, with each pair's limit speed marked (dotted, same colour)."""
    figure, (cost, power) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e")
    for (label, (cot, peak)), colour in zip(curves.items(), colours):
        cost.plot(speeds, cot, "o-", color=colour, markersize=3, label=label)
        power.plot(speeds, peak, "o-", color=colour, markersize=3, label=label)
        limit = limits[label]
        if 0.0 < limit < np.inf and limit <= speeds.max() * 1.05:
            for axes in (cost, power):
                axes.axvline(limit, color=colour, linestyle=":", linewidth=1.2)
    cost.set_ylabel("cost of transport [-]")
    power.set_ylabel("peak motor power [W]")
    for axes in (cost, power):
        axes.set_xlabel("body speed $v$ [m/s]")
        axes.grid(True, color="0.9")
        axes.set_ylim(bottom=0)
    power.legend(frameon=False, fontsize=9, title="swing laws (dotted: limit speed)", title_fontsize=9)
    figure.suptitle(f"Motor energy against speed ({subtitle})", fontsize=11)
    figure.tight_layout()
    return figure


def convergence_figure(history: np.ndarray, label: str, sense: str, subtitle: str = "", polished: bool = True):
    """The best feasible objective after each generation (and after the polish)."""
    figure, axes = plt.subplots(figsize=(6.5, 4))
    generations = history[:-1] if polished else history
    axes.plot(np.arange(1, generations.size + 1), generations, "-", color="C0", label="differential evolution")
    if polished:
        axes.plot([generations.size + 1], history[-1:], "o", color="C3", label="after the local polish")
    axes.set_xlabel("generation")
    axes.set_ylabel(f"best feasible {label}")
    axes.grid(True, color="0.9")
    axes.legend(loc="lower right" if sense == "maximize" else "upper right", fontsize=8)
    axes.set_title(f"Convergence: {sense} {label}" + (f"\n{subtitle}" if subtitle else ""), fontsize=10)
    return figure
