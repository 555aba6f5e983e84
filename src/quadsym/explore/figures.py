"""The explorer's Bokeh figures and the data they draw.

The ``*_data`` functions turn a design's views into plain columns (numpy only); the
figure classes own the Bokeh models and update them in place, so that a knob sends
only new columns to the browser.  Styles follow the gallery's: a colour per leg, the
swing of each leg as a band, jumps as open (before) and filled (after) markers.

Over stepped ground the side view is the world's (X along the walk, Z up from the
flat ground before the first edge) and follows the body: the treads and risers, each
stance's foothold as a cross, the body at h + z_b (``present.animation``'s drawing)."""

from __future__ import annotations

import numpy as np
from bokeh.models import (
    Arrow,
    BoxAnnotation,
    ColorBar,
    ColumnDataSource,
    HoverTool,
    Label,
    LinearColorMapper,
    Range1d,
    Span,
    TapTool,
    VeeHead,
)
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from quadsym.explore.views import DesignViews
from quadsym.model.quantities import FORCES
from quadsym.model.robot import LEGS
from quadsym.present.animation import LEG_COLOURS, POLYGON_ORDER, body_outline, ground_profile, tilted
from quadsym.present.curves import QUANTITIES

TITLES = {q.name: f"{q.label} [{q.unit}]" for q in FORCES}
# The length [m] of the largest normal force's arrow.
ARROW_LENGTH = 0.1
# Over stepped ground: the ground profile drawn this far [m] either side of the body.
PROFILE_REACH = 3.0
# An infinite (unbounded) sweep value: beyond the colour scale, the sweep figures' magenta.
UNBOUNDED_COLOUR = "#ff00ff"


def force_data(views: DesignViews, quantity: str) -> dict:
    """Columns t, B1..B4 over one period, NaN between phases (lines break at the jumps)
    and, for the ground forces, while the leg swings."""
    t, values = views.curves.joined(quantity)
    return {"t": t, **{leg: values[i] for i, leg in enumerate(LEGS)}}


def friction_data(views: DesignViews) -> dict:
    """The friction ratio figure's columns: t, B1..B4 of |F|/N (NaN while a leg swings
    and between phases, drawn at the axis's top beyond it, as an unloaded foot's
    infinite ratio), the slipping points (x, y, colour) and the axis's top."""
    friction = views.friction
    ratio = friction.ratio
    finite = ratio[np.isfinite(ratio)]
    mu = friction.mu
    ceiling = max(1.0, 2.0 * mu) if mu is not None else 2.0
    largest = max(float(finite.max()) if finite.size else 0.0, mu or 0.0)
    top = min(ceiling, 1.1 * largest) if largest > 0.0 else ceiling
    drawn = np.where(np.isnan(ratio), np.nan, np.minimum(ratio, top))
    ends = np.cumsum([t.size for t in views.curves.t])[:-1]
    t = np.insert(friction.t, ends, np.nan)
    lines = np.insert(drawn, ends, np.nan, axis=1)
    legs, points = np.nonzero(friction.slipping)
    return {
        "lines": {"t": t, **{leg: lines[i] for i, leg in enumerate(LEGS)}},
        "slipping": {
            "x": friction.t[points].tolist(),
            "y": drawn[legs, points].tolist(),
            "colour": [LEG_COLOURS[leg] for leg in legs],
        },
        "top": float(top),
    }


def jump_data(views: DesignViews, quantity: str) -> dict:
    """Where a leg's value jumps at a phase boundary: x, before, after (0 for a foot not
    down), the leg and its colour."""
    curves = views.curves
    columns = {"x": [], "before": [], "after": [], "colour": [], "leg": []}
    for leg, before_phase, before, after in curves.jumps(quantity):
        columns["x"].append(float(curves.t[before_phase][-1]))
        columns["before"].append(float(np.nan_to_num(before)))
        columns["after"].append(float(np.nan_to_num(after)))
        columns["colour"].append(LEG_COLOURS[leg])
        columns["leg"].append(LEGS[leg])
    return columns


def machine_data(views: DesignViews, i: int) -> dict:
    """The machine at frame i: legs (side view, turned by the slope), ground-force
    arrows, the feet and support polygon (top view), the centre of mass.  Over stepped
    ground the side view in the world frame: legs, arrows and body at the body's
    world position and height, the ground profile, the footholds, and the side view's
    x range about the body ("x_range")."""
    frames, robot = views.frames, views.design.robot
    slope = views.design.gait.slope
    p, res = frames.points, frames.result
    stepped = frames.stepped

    def place(x, z):
        return frames.world(x, z, i) if stepped else tilted(x, z, slope)

    scale = ARROW_LENGTH / max(1.0, float(np.max(res.N)))
    legs_x, legs_z, feet, arrows = [], [], {"x": [], "y": [], "fill": [], "colour": []}, []
    for leg in range(4):
        chain = [p[name][:, leg, i] for name in ("A", "C8", "C7", "C6", "C5", "C6", "D", "C8")]
        x, z = place(np.array([c[0] for c in chain]), np.array([c[2] for c in chain]))
        legs_x.append(x.tolist())
        legs_z.append(z.tolist())
        foot, down = p["C5"][:, leg, i], bool(res.support[leg, i])
        feet["x"].append(float(foot[0]))
        feet["y"].append(float(foot[1]))
        feet["fill"].append(LEG_COLOURS[leg] if down else "white")
        feet["colour"].append(LEG_COLOURS[leg])
        if down:
            start = place(foot[0], foot[2])
            push = tilted(res.F[leg, i] * scale, res.N[leg, i] * scale, slope)
            arrows.append((start[0], start[1], start[0] + push[0], start[1] + push[1], LEG_COLOURS[leg]))
    support = [leg for leg in POLYGON_ORDER if res.support[leg, i]]
    polygon = {"x": [float(p["C5"][0, leg, i]) for leg in support], "y": [float(p["C5"][1, leg, i]) for leg in support]}
    arrow_columns = dict(zip(("x0", "z0", "x1", "z1", "colour"), map(list, zip(*arrows)))) if arrows else {}
    footholds = {"x": [], "z": [], "colour": []}
    if stepped:
        travel = float(res.gait.v * frames.t[i])
        ground = ground_profile(frames.ground, travel - PROFILE_REACH, travel + PROFILE_REACH)
        outline, plan = body_outline(robot)
        side = frames.world(outline[0], outline[1], i)
        stances = res.footholds
        footholds = {
            "x": [s.X for s in stances],
            "z": [s.Z for s in stances],
            "colour": [LEG_COLOURS[LEGS.index(s.leg)] for s in stances],
        }
    else:
        ground = tilted(np.array([-2.0, 2.0]), np.array([-robot.h, -robot.h]), slope)
        side, plan = body_outline(robot, slope)
    extra = {"body_height": float(frames.body_height[i]), "travel": travel} if stepped else {}
    return {
        **extra,
        "footholds": footholds,
        "body_side": {"x": side[0].tolist(), "z": side[1].tolist()},
        "body_top": {"x": plan[0].tolist(), "y": plan[1].tolist()},
        "legs": {"x": legs_x, "z": legs_z, "colour": list(LEG_COLOURS)},
        "arrows": arrow_columns or {"x0": [], "z0": [], "x1": [], "z1": [], "colour": []},
        "feet": feet,
        "polygon": polygon,
        "centre": {"x": [float(frames.centre[0, i])], "y": [float(frames.centre[1, i])]},
        "ground": {"x": ground[0].tolist(), "z": ground[1].tolist()},
        "t": float(frames.t[i]),
        "margin": float(res.stability_margin[i]),
    }


def side_extent(views: DesignViews, margin: float = 0.05) -> tuple:
    """The side view's corners (x, z) [m]: every joint of every frame, the body and the
    ground under the feet, as drawn (turned by the slope), with ``margin`` around.
    Over stepped ground x about the body (the view follows it) and z the world's."""
    slope = views.design.gait.slope
    points = views.frames.points
    if views.frames.stepped:
        return _stepped_side_extent(views, margin)
    x = np.concatenate([points[name][0].ravel() for name in points])
    z = np.concatenate([points[name][2].ravel() for name in points])
    x, z = tilted(x, z, slope)
    side, _ = body_outline(views.design.robot, slope)
    feet_x = points["C5"][0].ravel()
    ground = tilted(feet_x, np.full(feet_x.shape, -views.design.robot.h), slope)
    xs = np.concatenate([x, side[0], ground[0]])
    zs = np.concatenate([z, side[1], ground[1]])
    return (float(xs.min()) - margin, float(zs.min()) - margin), (float(xs.max()) + margin, float(zs.max()) + margin)


def _stepped_side_extent(views: DesignViews, margin: float) -> tuple:
    frames = views.frames
    points, robot = frames.points, views.design.robot
    lift = robot.h + frames.body_height
    x = np.concatenate([points[name][0].ravel() for name in points])
    z = np.concatenate([(points[name][2] + lift).ravel() for name in points])
    outline, _ = body_outline(robot)
    travel = frames.result.gait.v * frames.t
    reach = float(np.abs(x).max())
    _, treads = ground_profile(frames.ground, float(travel.min()) - reach, float(travel.max()) + reach)
    xs = np.concatenate([x, outline[0]])
    zs = np.concatenate([z, outline[1] + lift.min(), outline[1] + lift.max(), treads])
    return (float(xs.min()) - margin, float(zs.min()) - margin), (float(xs.max()) + margin, float(zs.max()) + margin)


class ForcePlots:
    """N, F, F_D and F_A over one period: the swings as bands, the jumps, the limit
    speed's instant and the time cursor shared with the machine; then the friction
    ratio each foot needs, with the split's mu and the slipping points."""

    def __init__(self, width: int = 470, height: int = 230):
        self.sources, self.jumps, self.bands, self.band_labels = {}, {}, {}, {}
        self.cursors, self.limits, self.figures = [], [], []
        # One period, exactly (a data range would pad it and round it to its ticks).
        self.time_range = Range1d(0.0, 1.0, name="time-range")
        for quantity in QUANTITIES:
            fig = figure(
                width=width,
                height=height,
                title=TITLES[quantity],
                x_range=self.time_range,
                x_axis_label="t [s]",
                y_axis_label=f"{quantity} [N]",
                tools="pan,wheel_zoom,box_zoom,reset,save",
                name=f"figure-{quantity}",
            )
            source = ColumnDataSource({"t": [], **{leg: [] for leg in LEGS}}, name=f"force-{quantity}")
            # Numbers from the start: replacing the default edges (frame nodes, models)
            # would make Bokeh walk the whole document once for each edge set.
            self.bands[quantity] = [
                BoxAnnotation(left=0.0, right=0.0, fill_alpha=0.07, fill_color="black", level="underlay")
                for _ in range(4)
            ]
            self.band_labels[quantity] = [
                Label(
                    x=0, y=0, y_units="screen", text="", text_font_size="8pt", text_color="#595959", text_align="center"
                )
                for _ in range(4)
            ]
            for band, text in zip(self.bands[quantity], self.band_labels[quantity]):
                fig.add_layout(band)
                fig.add_layout(text)
            for leg, colour in zip(LEGS, LEG_COLOURS):
                fig.line("t", leg, source=source, color=colour, line_width=2, legend_label=leg)
            jumps = ColumnDataSource({"x": [], "before": [], "after": [], "colour": [], "leg": []})
            fig.segment("x", "before", "x", "after", source=jumps, color="colour", line_dash="dotted")
            fig.scatter("x", "before", source=jumps, size=7, line_color="colour", fill_color="white")
            fig.scatter("x", "after", source=jumps, size=7, line_color="colour", fill_color="colour")
            cursor = Span(location=0.0, dimension="height", line_color="black", line_width=1, name=f"cursor-{quantity}")
            limit = Span(
                location=0.0,
                dimension="height",
                line_color="#7f007f",
                line_dash="dashed",
                line_width=2,
                name=f"limit-{quantity}",
            )
            fig.add_layout(cursor)
            fig.add_layout(limit)
            fig.legend.location = "top_left"
            fig.legend.orientation = "horizontal"
            fig.legend.label_text_font_size = "8pt"
            fig.legend.background_fill_alpha = 0.6
            self.sources[quantity], self.jumps[quantity] = source, jumps
            self.cursors.append(cursor)
            self.limits.append(limit)
            self.figures.append(fig)
        self._friction_figure(width, height)

    def _friction_figure(self, width: int, height: int) -> None:
        """|F|/N per support foot, the split's mu dashed, the slipping points as crosses."""
        fig = figure(
            width=width,
            height=height,
            title="friction ratio |F|/N each foot needs",
            x_range=self.time_range,
            x_axis_label="t [s]",
            y_axis_label="|F|/N",
            y_range=Range1d(0.0, 2.0),
            tools="pan,wheel_zoom,box_zoom,reset,save",
            name="figure-friction",
        )
        self.friction = ColumnDataSource({"t": [], **{leg: [] for leg in LEGS}}, name="friction-ratio")
        self.slipping = ColumnDataSource({"x": [], "y": [], "colour": []}, name="friction-slipping")
        for leg, colour in zip(LEGS, LEG_COLOURS):
            fig.line("t", leg, source=self.friction, color=colour, line_width=2, legend_label=leg)
        fig.scatter("x", "y", source=self.slipping, marker="x", size=9, color="colour", line_width=2)
        self.mu_line = Span(location=0.0, dimension="width", line_color="black", line_dash="dashed", name="mu-line")
        fig.add_layout(self.mu_line)
        cursor = Span(location=0.0, dimension="height", line_color="black", line_width=1, name="cursor-friction")
        fig.add_layout(cursor)
        fig.legend.location = "top_left"
        fig.legend.orientation = "horizontal"
        fig.legend.label_text_font_size = "8pt"
        fig.legend.background_fill_alpha = 0.6
        self.cursors.append(cursor)
        self.figures.append(fig)

    def _enough_bands(self, count: int) -> None:
        """At least ``count`` swing bands in each figure (a crossing has more than four);
        the ones beyond ``count`` hidden."""
        for quantity, fig in zip(QUANTITIES, self.figures):
            bands, labels = self.bands[quantity], self.band_labels[quantity]
            while len(bands) < count:
                bands.append(BoxAnnotation(left=0.0, right=0.0, fill_alpha=0.07, fill_color="black", level="underlay"))
                labels.append(
                    Label(
                        x=0,
                        y=0,
                        y_units="screen",
                        text="",
                        text_font_size="8pt",
                        text_color="#595959",
                        text_align="center",
                    )
                )
                fig.add_layout(bands[-1])
                fig.add_layout(labels[-1])
            for k, (band, text) in enumerate(zip(bands, labels)):
                band.visible = text.visible = k < count

    def update(self, views: DesignViews) -> None:
        swings = views.swings
        self._enough_bands(len(swings))
        named = "{} swings" if len(swings) <= 8 else "{}"  # a crossing's many bands: the leg alone
        for quantity in QUANTITIES:
            self.sources[quantity].data = force_data(views, quantity)
            self.jumps[quantity].data = jump_data(views, quantity)
            for band, text, swing in zip(self.bands[quantity], self.band_labels[quantity], swings):
                band.left, band.right = swing.start, swing.end
                band.fill_color = LEG_COLOURS[LEGS.index(swing.leg)]
                text.x, text.y, text.text = 0.5 * (swing.start + swing.end), 4, named.format(swing.leg)
        start, end = float(views.curves.t[0][0]), float(views.curves.t[-1][-1])
        self.time_range.update(start=start, end=end, reset_start=start, reset_end=end)
        limit = views.limit
        binds = limit is not None and np.isfinite(limit.v)
        for span, fig, quantity in zip(self.limits, self.figures, QUANTITIES):
            span.visible = binds
            span.location = limit.fraction * end if binds else start
            where = f"; dashed: where v_max binds ({limit.leg})" if binds else ""
            fig.title.text = TITLES[quantity] + where

        self._update_friction(views)

    def _update_friction(self, views: DesignViews) -> None:
        data = friction_data(views)
        self.friction.data, self.slipping.data = data["lines"], data["slipping"]
        fig = self.figures[-1]
        fig.y_range.start, fig.y_range.end = 0.0, data["top"]
        mu = views.friction.mu
        self.mu_line.visible = mu is not None
        self.mu_line.location = mu if mu is not None else 0.0
        slipping = len(data["slipping"]["x"])
        if mu is None:
            fig.title.text = "friction ratio |F|/N each foot needs (no mu set: unbounded)"
        else:
            fig.title.text = f"friction ratio |F|/N; dashed: mu = {mu:g}" + (
                f"; x: {slipping} points where no split fits the cones" if slipping else ""
            )

    def move_cursor(self, t: float) -> None:
        for cursor in self.cursors:
            cursor.location = t


class MachineViews:
    """The side view (x, z; the ground at its slope) and the top view (x, y)."""

    def __init__(self, width: int = 470):
        self.legs = ColumnDataSource({"x": [], "z": [], "colour": []}, name="machine-legs")
        self.arrows = ColumnDataSource({"x0": [], "z0": [], "x1": [], "z1": [], "colour": []}, name="machine-arrows")
        self.feet = ColumnDataSource({"x": [], "y": [], "fill": [], "colour": []}, name="machine-feet")
        self.polygon = ColumnDataSource({"x": [], "y": []}, name="machine-polygon")
        self.centre = ColumnDataSource({"x": [], "y": []}, name="machine-centre")
        self.ground = ColumnDataSource({"x": [], "z": []})
        self.footholds = ColumnDataSource({"x": [], "z": [], "colour": []}, name="machine-footholds")
        self.follow = None  # over stepped ground: the side view's x range about the body
        self.body_side = ColumnDataSource({"x": [], "z": []})
        self.body_top = ColumnDataSource({"x": [], "y": []})
        # Each view its own x range: turned by a slope, the side view reaches further.
        common = dict(width=width, tools="pan,wheel_zoom,reset,save")
        self.side = figure(
            height=250,
            title="side view: ground forces as arrows",
            x_axis_label="x [m]",
            y_axis_label="z [m]",
            x_range=Range1d(-0.6, 0.6, name="side-x-range"),
            y_range=Range1d(-0.3, 0.1, name="side-y-range"),
            **common,
        )
        self.side.line("x", "z", source=self.ground, color="#7f7f7f", line_width=1.5)
        self.side.patch("x", "z", source=self.body_side, color="#d9d9d9")
        self.side.scatter("x", "z", source=self.footholds, marker="x", size=9, color="colour", line_width=2)
        self.side.multi_line("x", "z", source=self.legs, color="colour", line_width=3)
        self.side.add_layout(
            Arrow(
                end=VeeHead(size=8, fill_color="black"),
                source=self.arrows,
                x_start="x0",
                y_start="z0",
                x_end="x1",
                y_end="z1",
                line_color="colour",
                line_width=2,
            )
        )
        self.top = figure(
            height=250,
            title="top view",
            x_axis_label="x [m]",
            x_range=Range1d(-0.6, 0.6),
            y_range=Range1d(-0.5, 0.5),
            **common,
        )
        self.top.yaxis.axis_label = "y [m]"
        self.top.patch("x", "y", source=self.body_top, color="#d9d9d9")
        self.top.patch("x", "y", source=self.polygon, fill_color="#2ca02c", fill_alpha=0.15, line_color="#2ca02c")
        self.top.scatter("x", "y", source=self.feet, size=12, fill_color="fill", line_color="colour", line_width=2)
        self.top.scatter("x", "y", source=self.centre, marker="cross", size=16, color="black", line_width=2)

    def update(self, views: DesignViews) -> None:
        low, high = side_extent(views)
        stepped = views.frames.stepped
        self.follow = (low[0], high[0]) if stepped else None
        shift = float(views.design.gait.v * views.frames.t[0]) if stepped else 0.0
        self.side.x_range.start, self.side.x_range.end = shift + low[0], shift + high[0]
        self.side.y_range.start, self.side.y_range.end = low[1], high[1]
        self.side.title.text = (
            "side view (world, following the body): treads, x footholds, ground forces as arrows"
            if stepped
            else "side view: ground forces as arrows"
        )
        self.side.xaxis.axis_label, self.side.yaxis.axis_label = ("X [m]", "Z [m]") if stepped else ("x [m]", "z [m]")
        p = views.frames.points
        reach = float(np.abs(p["C5"][0]).max()) * 1.2
        width = float(np.abs(p["C5"][1]).max()) * 1.2
        self.top.x_range.start, self.top.x_range.end = -reach, reach
        self.top.y_range.start, self.top.y_range.end = -width, width

    def draw(self, data: dict) -> None:
        self.legs.data = data["legs"]
        self.arrows.data = data["arrows"]
        self.feet.data = data["feet"]
        self.polygon.data = data["polygon"]
        self.centre.data = data["centre"]
        self.ground.data = data["ground"]
        self.footholds.data = data["footholds"]
        self.body_side.data = data["body_side"]
        self.body_top.data = data["body_top"]
        height = f", body raised {100 * data['body_height']:.1f} cm" if "body_height" in data else ""
        self.top.title.text = (
            f"top view at t = {data['t']:.2f} s: stability margin {100 * data['margin']:.1f} cm, + centre of mass"
            + height
        )
        if self.follow is not None and "travel" in data:
            self.side.x_range.start = data["travel"] + self.follow[0]
            self.side.x_range.end = data["travel"] + self.follow[1]


def cell_text(value: float) -> str:
    """A sweep cell's value as its tooltip says it."""
    if np.isnan(value):
        return "invalid"
    return "unbounded" if np.isinf(value) else f"{value:.6g}"


class HeatMap:
    """The sweep's heat map; a tap on a cell reports its index (row by row) to ``on_pick``.
    Invalid cells are grey, unbounded ones (inf) UNBOUNDED_COLOUR, beyond the scale."""

    def __init__(self, on_pick, width: int = 640, height: int = 460):
        self.source = ColumnDataSource(
            {"x": [], "y": [], "w": [], "h": [], "value": [], "shown": [], "error": []}, name="sweep-cells"
        )
        self.mapper = LinearColorMapper(palette=Viridis256, nan_color="#dddddd", high_color=UNBOUNDED_COLOUR)
        self.figure = figure(width=width, height=height, tools="tap,reset,save", title="sweep", name="sweep-map")
        self.figure.rect(
            "x",
            "y",
            "w",
            "h",
            source=self.source,
            fill_color={"field": "value", "transform": self.mapper},
            line_color=None,
            nonselection_fill_alpha=1.0,
        )
        self.figure.add_layout(ColorBar(color_mapper=self.mapper, width=12), "right")
        self.figure.add_tools(HoverTool(tooltips=[("x", "@x"), ("y", "@y"), ("value", "@shown"), ("", "@error")]))
        self.figure.select_one(TapTool).behavior = "select"
        self.on_pick = on_pick
        self.source.selected.on_change("indices", self._picked)

    def _picked(self, _attr, _old, new) -> None:
        if new:
            self.on_pick(int(new[0]))

    def show(self, x: np.ndarray, y: np.ndarray, values: np.ndarray, errors: np.ndarray, labels: tuple) -> None:
        xx, yy = np.meshgrid(x, y)
        step = lambda a: float(np.abs(np.diff(a)).min()) if a.size > 1 else max(abs(float(a[0])) * 0.1, 0.01)  # noqa: E731
        self.source.data = {
            "x": xx.ravel(),
            "y": yy.ravel(),
            "w": np.full(xx.size, step(x)),
            "h": np.full(xx.size, step(y)),
            "value": values.ravel(),
            "shown": [cell_text(v) for v in values.ravel()],
            "error": [str(e) for e in errors.ravel()],
        }
        self.source.selected.indices = []
        finite = values[np.isfinite(values)]
        if finite.size:
            low, high = float(finite.min()), float(finite.max())
            self.mapper.low, self.mapper.high = low, high if high > low else low + 1e-12
        self.figure.xaxis.axis_label, self.figure.yaxis.axis_label, self.figure.title.text = labels


__all__ = ["ForcePlots", "HeatMap", "MachineViews", "force_data", "jump_data", "machine_data"]
