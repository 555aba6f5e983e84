"""The explorer's page: the inputs on the left, the limit speed and the views on the right.

One ``Explorer`` per browser session.  A changed input is checked as the API checks
it; a bad entry gets the API's one-line message beside its field, and a design the
API refuses keeps the last valid views on the page.  The query string is the design
(``present.links``): opening a link restores it, every valid change rewrites it, and
Back and Forward return to the designs they pass.

The views are built by ``builds``: at once by default, and on a server off its event
loop, after the page is shown (``begin``), the newest request first and stopped when
the page closes (``explore.builds``)."""

from __future__ import annotations

import functools
import html
import io
import logging
import math
import time
from functools import partial

import numpy as np
import panel as pn

from quadsym.dynamics.split import Split
from quadsym.explore import one_line
from quadsym.explore.builds import InlineBuilds
from quadsym.explore.figures import ForcePlots, HeatMap, MachineViews, machine_data
from quadsym.explore.history import BrowserHistory
from quadsym.explore.inputs import DEGREES, GAIT_INPUTS, GROUND_INPUTS, ROBOT_GROUPS, SPLIT_INPUTS, field_inputs
from quadsym.explore.sweeping import QUANTITIES, SWEEP_FIELDS, SweepJob, sweep_spec
from quadsym.explore.views import FRAMES_PER_PERIOD
from quadsym.model.gait import Gait
from quadsym.model.gait_fields import GAIT_FIELDS
from quadsym.model.robot import FIELD_UNITS
from quadsym.model.robotfile import design_from_toml, setup_to_toml
from quadsym.present.links import Design, design_from_query, design_query, design_value, with_field
from quadsym.studies.energy import MOTOR_COLUMNS, MOTOR_NAMES

LOG = logging.getLogger("quadsym.explore")
# Milliseconds between looks at a running sweep.
SWEEP_POLL_MS = 250
STYLE = """
.field-error { color: #b00020; font-size: 12px; }
.status-error { color: #b00020; }
.notes { background: #fff6d5; padding: 4px 8px; border-radius: 4px; font-size: 13px; }
table.motors td, table.motors th { padding: 2px 8px; text-align: right; font-size: 13px; }
table.motors th { border-bottom: 1px solid #888; }
"""


def guarded(callback):
    """A page callback that never lets a traceback out: an unexpected error is one
    line in the server's log and on the page, and the page keeps its last views."""

    @functools.wraps(callback)
    def run(self, *args, **kwargs):
        try:
            return callback(self, *args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - see the docstring
            LOG.error("internal error in %s (%s: %s)", callback.__name__, type(exc).__name__, one_line(exc))
            self._status(f"internal error ({type(exc).__name__}: {one_line(exc)})", error=True)
            return None

    return run


class Explorer:
    """The page of one session, starting from ``start`` or, when given, the link's ``query``.

    ``builds``: how views are built (default ``InlineBuilds``: at once, and the page
    shows them when the constructor returns).  With other builds the first build
    waits for ``begin``."""

    def __init__(self, start: Design | None = None, query: str = "", builds=None):
        start = Design() if start is None else start
        self.design, link_errors = design_from_query(query) if query else (start, {})
        self.builds = InlineBuilds() if builds is None else builds
        self.history = BrowserHistory()
        self.history.param.watch(self._popped, "popped")
        self.views = None
        self._link_when_shown = None  # a slider let go: the design whose link to write once shown
        self.status_text = ""
        self._quiet = False
        self._blamed: set = set()  # fields showing a design-level message
        self.inputs = field_inputs()
        self.forces, self.machine = ForcePlots(), MachineViews()
        self.summary = pn.pane.HTML("", name="summary", css_classes=["summary"], width=960)
        self.notes = pn.pane.HTML("", css_classes=["notes"], visible=False, width=960)
        self.status = pn.pane.HTML("", css_classes=["status"], width=320)
        self.motors = pn.pane.HTML("", css_classes=["motor-table"])
        self.player = pn.widgets.Player(
            label="time",
            start=0,
            end=FRAMES_PER_PERIOD - 1,
            value=0,
            interval=150,
            loop_policy="loop",
            show_loop_controls=False,
            width=460,
            css_classes=["time-player"],
        )
        self.upload = pn.widgets.FileInput(accept=".toml", css_classes=["upload-toml"])
        self.upload_message = pn.pane.HTML("", css_classes=["field-message"], visible=False)
        self.download = pn.widgets.FileDownload(
            callback=self._toml,
            filename="design.toml",
            label="Download this design as TOML",
            width=300,
            css_classes=["download-toml"],
        )
        self.download_mjcf = pn.widgets.FileDownload(
            callback=self._mjcf,
            filename="design.xml",
            label="Download as MJCF for MuJoCo",
            width=300,
            css_classes=["download-mjcf"],
        )
        self._build_sweep()
        self._show_design(self.design)
        for field in self.inputs.values():
            field.watch(self._changed, settled=self._settled)
        self.player.param.watch(lambda _event: self._draw_frame(), "value")
        self.upload.param.watch(self._load, "value")
        unknown = [text for name, text in link_errors.items() if name not in self.inputs]
        self.link_message = pn.pane.HTML(
            "<br>".join(f"from the link: {html.escape(text)}" for text in unknown),
            css_classes=["field-error", "link-message"],
            visible=bool(unknown),
            width=320,
        )
        for name, text in link_errors.items():
            if name in self.inputs:
                self.inputs[name].tell(f"from the link: {text}")
        self.summary.object = '<div class="limit computing" data-v-max="">computing the design ...</div>'
        self._status("computing the design ...")
        self.layout = self._layout()
        if builds is None:
            self.begin()

    def begin(self) -> None:
        """Build and show the first design (a server calls it once the page is shown)."""
        self.refresh()

    # --- the design -------------------------------------------------------------------
    def _show_design(self, design: Design) -> None:
        """Set every input to the design, callbacks quiet."""
        self._quiet = True
        try:
            for name, field in self.inputs.items():
                field.show(design_value(design, name))
        finally:
            self._quiet = False

    def _load_design(self, design: Design, then=None, link: bool = True) -> None:
        """A whole new design (a robot file, a sweep's cell, Back or Forward): shown with
        every input set and the old messages cleared, or refused with the page as it
        was; ``then(shown)`` once it is decided."""

        def decided(shown: bool) -> None:
            if shown:
                self._show_design(self.design)
                for field in self.inputs.values():
                    field.tell("")
                self._blamed.clear()
                self.link_message.object, self.link_message.visible = "", False
            if then is not None:
                then(shown)

        self.set_design(design, link=link, then=decided)

    @property
    def shown_design(self) -> Design:
        """The design the views show: the last one the API accepted."""
        return self.views.design if self.views is not None else self.design

    @guarded
    def _changed(self, name: str) -> None:
        """An input changed: apply it, or say why not."""
        if self._quiet:
            return
        field = self.inputs[name]
        try:
            design = with_field(self.design, name, field.read())
        except ValueError as exc:
            field.tell(one_line(exc))
            self._blamed.discard(name)  # its own message now, not the design's
            self._status(f"{name} not applied; the views show the last valid design", error=True)
            return
        field.tell("")
        self.set_design(design, blame=name, link=not field.dragged)

    def set_design(self, design: Design, blame: str | None = None, link: bool = True, then=None) -> None:
        """Show a design, or the API's message beside ``blame`` when it is refused;
        ``then(shown)`` once it is decided.  ``link``: rewrite the URL (not while a
        slider is dragged: each would be a history entry)."""
        self.design = design
        self.refresh(blame, link, then)

    @guarded
    def refresh(self, blame: str | None = None, link: bool = True, then=None) -> None:
        """Build the current design's views and show them when they are ready."""
        design, started = self.design, time.perf_counter()
        if self.builds.busy:
            self._status("computing ...")
        self.builds.request(
            design,
            partial(self._show_views, blame, link, started, then),
            partial(self._refused, design, blame, then),
        )

    @guarded
    def _show_views(self, blame, link, started, then, views) -> None:
        for name in self._blamed:
            self.inputs[name].tell("")
        self._blamed.clear()
        self.views = views
        with pn.io.hold():
            last = views.frames.t.size - 1  # a crossing has more frames than a period
            if self.player.end != last:
                self.player.end = last
                if self.player.value > last:
                    self.player.value = 0
            self.forces.update(views)
            self.machine.update(views)
            self._draw_frame()
            self.summary.object = summary_html(views)
            self.motors.object = motor_html(views)
            self.notes.object = "<br>".join(html.escape(note) for note in views.notes)
            self.notes.visible = bool(views.notes)
            self._status(f"design shown ({1e3 * (time.perf_counter() - started):.0f} ms)")
            if link or views.design == self._link_when_shown:
                self.write_link()
                self._link_when_shown = None
        if then is not None:
            then(True)

    @guarded
    def _refused(self, design, blame, then, exc) -> None:
        if blame is not None:
            self.inputs[blame].tell(one_line(exc))
            self._blamed.add(blame)
        elif self.design is design:  # a whole design refused: the page keeps the one it shows
            self.design = self.shown_design
        self._status(f"not shown: {one_line(exc)}; the views show the last valid design", error=True)
        if then is not None:
            then(False)

    @guarded
    def _settled(self) -> None:
        """A slider let go: its design gets its link once it is shown (maybe already)."""
        if self.views is not None and self.views.design == self.design:
            self.write_link()
        else:
            self._link_when_shown = self.design

    @guarded
    def write_link(self) -> None:
        """The URL's query string: the design shown (a new history entry when it changed)."""
        self.history.search = design_query(self.shown_design)

    @guarded
    def _popped(self, event) -> None:
        """Back or Forward: the design of the address the browser went to."""
        if not event.new:
            return
        query = event.new.lstrip("?")
        self.history.popped = ""  # ready for the next one, which may be the same address
        design, errors = design_from_query(query)
        self.history.search = query  # the browser is there already: no new entry
        self._load_design(design, link=False)
        if errors:
            text = "; ".join(errors.values())
            self.link_message.object = f"from the link: {html.escape(text)}"
            self.link_message.visible = True

    def _status(self, text: str, error: bool = False) -> None:
        kind = "status-error" if error else "status-ok"
        self.status_text = text
        self.status.object = f'<span class="{kind}">{html.escape(text)}</span>'

    @guarded
    def _draw_frame(self) -> None:
        if self.views is None:
            return
        i = min(int(self.player.value), self.views.frames.t.size - 1)
        data = machine_data(self.views, i)
        self.machine.draw(data)
        self.forces.move_cursor(data["t"])

    # --- robot files ------------------------------------------------------------------
    @guarded
    def _load(self, event) -> None:
        source = f"robot file {self.upload.filename or ''}".strip()
        try:
            text = event.new.decode("utf-8-sig")
            robot, gait_fields, split_fields = design_from_toml(text, source)
            split = Split(**split_fields)
            design = Design(robot, Gait(**gait_fields), split.criterion, split.stiffness, split.lateral, split.mu)
        except UnicodeDecodeError:
            self._upload_message(f"{source} is not UTF-8 text (a TOML file is)")
            return
        except ValueError as exc:
            self._upload_message(one_line(exc))
            return
        self._load_design(
            design,
            then=lambda shown: self._upload_message("" if shown else f"{source} was read, but: {self.status_text}"),
        )

    def _upload_message(self, text: str) -> None:
        self.upload_message.object = f'<span class="field-error">{html.escape(text)}</span>' if text else ""
        self.upload_message.visible = bool(text)

    def _toml(self):
        """The design shown, as a robot file (for the download button, which takes no error)."""
        try:
            return io.StringIO(self._toml_text())
        except Exception as exc:  # noqa: BLE001 - the page shows one line, never a traceback
            LOG.error("internal error writing TOML (%s: %s)", type(exc).__name__, one_line(exc))
            return io.StringIO(f"# quadsym explore could not write this design: {one_line(exc)}\n")

    def _mjcf(self):
        """The design shown as an MJCF file (quadsym export --mjcf), a keyframe a quarter
        into each of its first four phases; one comment line where it cannot be written."""
        try:
            return io.StringIO(self._mjcf_text())
        except Exception as exc:  # noqa: BLE001 - the page shows one line, never a traceback
            LOG.error("could not write MJCF (%s: %s)", type(exc).__name__, one_line(exc))
            return io.StringIO(f"<!-- quadsym explore could not write this design as MJCF: {one_line(exc)} -->\n")

    def _mjcf_text(self) -> str:
        from quadsym.model.gait import schedule
        from quadsym.sim.mjcf import mjcf_text

        design = self.shown_design
        split = Split(**{**design.split, "lateral": True})  # MuJoCo's feet have friction across the walk too
        phases = schedule(design.robot, design.gait)
        return mjcf_text(design.robot, design.gait, times=phases.phase_start[:4] + phases.T / 4, split=split)

    def _toml_text(self) -> str:
        design = self.shown_design
        header = "A design from quadsym explore; quadsym explore --robot FILE opens it again."
        return setup_to_toml(design.robot, design.gait, header=header, split=Split(**design.split))

    def close(self) -> None:
        """The session ended: stop its builds and its sweep."""
        self.builds.close()
        if self.job is not None:
            self.job.cancel()
        if self._poller is not None:
            self._poller.stop()
            self._poller = None

    # --- the sweep tab ----------------------------------------------------------------
    def _build_sweep(self) -> None:
        self.sweep_x = pn.widgets.Select(label="x field", options=list(SWEEP_FIELDS), value="L2", width=150)
        self.sweep_y = pn.widgets.Select(label="y field", options=list(SWEEP_FIELDS), value="h", width=150)
        self.sweep_x_range = pn.widgets.TextInput(label="x from, to, points", width=200, css_classes=["sweep-x-range"])
        self.sweep_y_range = pn.widgets.TextInput(label="y from, to, points", width=200, css_classes=["sweep-y-range"])
        self.sweep_quantity = pn.widgets.Select(label="show", options=list(QUANTITIES), value="v_max", width=180)
        self.sweep_run = pn.widgets.Button(label="Run sweep", color="primary", width=120, css_classes=["sweep-run"])
        self.sweep_progress = pn.indicators.Progress(value=0, max=100, width=400)
        self.sweep_status = pn.pane.HTML("", css_classes=["sweep-status"], width=640)
        self.heat = HeatMap(self._pick)
        self.job: SweepJob | None = None
        self._poller = None
        for select, text in ((self.sweep_x, self.sweep_x_range), (self.sweep_y, self.sweep_y_range)):
            text.value = self._default_range(select.value)
            select.param.watch(lambda event, text=text: setattr(text, "value", self._default_range(event.new)), "value")
        self.sweep_run.on_click(lambda _event: self.start_sweep())

    def _default_range(self, name: str) -> str:
        value = float(design_value(self.shown_design, name))
        value = math.degrees(value) if name in DEGREES else value
        low, high = (0.8 * value, 1.2 * value) if value else (-10.0, 10.0) if name in DEGREES else (-0.1, 0.1)
        if name == "duty":
            low, high = 0.75, 0.9
        return f"{min(low, high):.4g}, {max(low, high):.4g}, 11"

    @guarded
    def start_sweep(self) -> bool:
        """Start the sweep the tab describes (a running one is cancelled)."""
        try:
            x_name, y_name = self.sweep_x.value, self.sweep_y.value
            x_range = _range(x_name, self.sweep_x_range.label, self.sweep_x_range.value)
            y_range = _range(y_name, self.sweep_y_range.label, self.sweep_y_range.value)
            spec = sweep_spec(x_name, x_range, y_name, y_range, self.sweep_quantity.value)
        except ValueError as exc:
            self.sweep_status.object = f'<span class="field-error">{html.escape(one_line(exc))}</span>'
            return False
        if self.job is not None:
            self.job.cancel()
        self.job = SweepJob(self.shown_design, spec)
        self.sweep_progress.value = 0
        self.sweep_status.object = f"running {spec.x_values.size * spec.y_values.size} cases ..."
        self.poll_sweep()  # the new grid at once, empty: no click lands on the old one
        self.job.start()
        if self._poller is None and pn.state.curdoc is not None:
            self._poller = pn.state.add_periodic_callback(self.poll_sweep, period=SWEEP_POLL_MS)
        return True

    @guarded
    def poll_sweep(self) -> None:
        """Show the running sweep's progress and the rows done so far."""
        job = self.job
        if job is None:
            return
        spec, done, finished = job.spec, job.done, job.finished  # before the rows: none is missed
        self.sweep_progress.value = int(round(100 * done / job.rows))
        unit = QUANTITIES[spec.quantity]
        labels = (
            _axis_label(spec.x_name),
            _axis_label(spec.y_name),
            f"{spec.quantity} [{unit}]" if unit else spec.quantity,
        )
        axes = [
            np.degrees(a) if n in DEGREES else a
            for n, a in ((spec.x_name, spec.x_values), (spec.y_name, spec.y_values))
        ]
        self.heat.show(*axes, job.values.copy(), job.errors.copy(), labels)
        if not finished:
            return
        if job.failure:
            self.sweep_status.object = f'<span class="field-error">{html.escape(job.failure)}</span>'
        else:
            valid = int(np.isfinite(job.values).sum())
            self.sweep_status.object = (
                f"done: {valid} of {job.values.size} cases valid (grey: invalid, hover for why); "
                "click a cell to load its design"
            )
        if self._poller is not None:
            self._poller.stop()
            self._poller = None

    @guarded
    def _pick(self, cell: int) -> None:
        """A heat-map cell clicked (its index, row by row): load the sweep's design with its two values."""
        job = self.job
        if job is None:
            return
        row, column = divmod(cell, job.spec.x_values.size)
        x, y = float(job.spec.x_values[column]), float(job.spec.y_values[row])
        try:
            design = with_field(with_field(job.design, job.spec.x_name, x), job.spec.y_name, y)
        except ValueError as exc:
            self.sweep_status.object = f'<span class="field-error">{html.escape(one_line(exc))}</span>'
            return
        loaded = f"loaded {job.spec.x_name} = {x:.6g}, {job.spec.y_name} = {y:.6g}"

        def decided(shown: bool) -> None:
            self.sweep_status.object = (
                loaded if shown else f"that case cannot be shown: {html.escape(self.status_text)}"
            )

        self._load_design(design, then=decided)

    # --- the page ---------------------------------------------------------------------
    def _layout(self):
        fields = self.inputs
        cards = [
            pn.Card(*[fields[n].panel for n in GAIT_INPUTS], title="Gait", collapsed=False, width=330),
            pn.Card(*[fields[n].panel for n in GROUND_INPUTS], title="Steps and stairs", collapsed=True, width=330),
            pn.Card(*[fields[n].panel for n in SPLIT_INPUTS], title="Friction split", collapsed=True, width=330),
        ]
        cards += [
            pn.Card(*[fields[n].panel for n in names], title=title, collapsed=True, width=330)
            for title, names in ROBOT_GROUPS
        ]
        cards.append(
            pn.Card(
                pn.pane.HTML("Load a robot TOML file (as <code>--robot</code> reads it):"),
                self.upload,
                self.upload_message,
                self.download,
                pn.pane.HTML("For the MuJoCo physics engine (as <code>quadsym export --mjcf</code> writes it):"),
                self.download_mjcf,
                title="Robot file",
                collapsed=True,
                width=330,
            )
        )
        sidebar = pn.Column(
            pn.pane.HTML("<h2 style='margin:4px 0'>quadsym explore</h2>"),
            self.status,
            self.link_message,
            *cards,
            width=345,
        )
        design_tab = pn.Column(
            pn.Row(self.machine.side, self.machine.top),
            self.player,
            pn.GridBox(*self.forces.figures, ncols=2),
        )
        sweep_tab = pn.Column(
            pn.Row(self.sweep_x, self.sweep_x_range, self.sweep_y, self.sweep_y_range),
            pn.Row(self.sweep_quantity, self.sweep_run, self.sweep_progress),
            self.sweep_status,
            self.heat.figure,
        )
        tabs = pn.Tabs(("Forces and machine", design_tab), ("Motors", self.motors), ("Sweep", sweep_tab))
        main = pn.Column(self.summary, self.notes, tabs)
        return pn.Row(pn.pane.HTML(f"<style>{STYLE}</style>", width=0, height=0, margin=0), self.history, sidebar, main)


def _range(field: str, label: str, text: str) -> tuple:
    """(start, stop, points) of a sweep range as typed; a degree field's in degrees, as its slider."""
    parts = [part.strip() for part in text.split(",")]
    try:
        start, stop, points = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise IndexError
    except (ValueError, IndexError):
        raise ValueError(f"{label} expects 'from, to, points', e.g. '0.35, 0.55, 11', got {text!r}") from None
    if field in DEGREES:
        start, stop = math.radians(start), math.radians(stop)
    return start, stop, points


def _axis_label(name: str) -> str:
    """A sweep axis's label, in the unit the tab takes (a degree field's in degrees)."""
    unit = GAIT_FIELDS[name].shown_unit if name in GAIT_FIELDS else FIELD_UNITS.get(name, "")
    return f"{name} [{unit}]" if unit else name


def summary_html(views) -> str:
    """The limit speed (with data attributes holding the exact numbers, and the gait's
    speed v whose views these are) and the cost of transport."""
    gait = views.design.gait
    energy = views.energy
    cost = (
        f'<div class="cot" data-cot="{energy.cost_of_transport!r}">Cost of transport at v: '
        f"<b>{energy.cost_of_transport:.4f}</b> (with regeneration {energy.cost_of_transport_regen:.4f}); "
        f"{energy.energy_per_metre:.3g} J/m, period {energy.period:.3g} s.</div>"
        if energy is not None
        else ""
    )
    if views.limit is None:
        return f'<div class="limit" data-v="{gait.v!r}" data-v-max="">{html.escape(views.unavailable)}</div>' + cost
    limit = views.limit
    attributes = (
        f'data-v="{gait.v!r}" data-v-max="{limit.v!r}" data-leg="{limit.leg}" data-fraction="{limit.fraction!r}"'
    )
    if math.isinf(limit.v):
        text = f'<b>no limit speed (<span class="v-max">inf</span>)</b>: {html.escape(limit.reason)}.'
    else:
        share = f", the gait's v = {gait.v:.4g} m/s is {100 * gait.v / limit.v:.0f} % of it" if limit.v > 0 else ""
        where = f"{limit.leg}, at {100 * limit.fraction:.2f} % of the period (t = {limit.t:.4f} s at v_max)"
        text = (
            f'<b>limit speed v<sub>max</sub> = <span class="v-max">{limit.v:.5f}</span> m/s</b>{share}.<br>'
            f"Binds at {html.escape(where)}: {html.escape(limit.reason)}."
        )
    return f'<div class="limit" {attributes}>{text}</div>' + slopes_html(views) + cost


def slopes_html(views) -> str:
    """The limit slopes up and down at the split's mu (data attributes: the slopes in rad)."""
    if views.slopes is None:
        return '<div class="slopes" data-up="" data-down="">limit slopes: only for a gait without bank</div>'
    up, down = views.slopes
    at = "unbounded friction" if math.isinf(up.mu) else f"mu = {up.mu:g}"

    def one(limit) -> str:
        if limit.reason == "none":
            return f"beyond {abs(limit.degrees):.1f}&deg;"
        where = f" ({html.escape(limit.reason)}, {limit.leg} at t = {limit.t:.4f} s)" if limit.leg else ""
        return f"{abs(limit.degrees):.3f}&deg;{where}"

    return (
        f'<div class="slopes" data-up="{up.slope!r}" data-down="{down.slope!r}">'
        f"Limit slope at {at} and v: up <b>{one(up)}</b>, down <b>{one(down)}</b>.</div>"
    )


def motor_html(views) -> str:
    """The motor table: peak and RMS force, speed, power and work per slider motor."""
    if not views.motors:
        return f"<p>{html.escape(views.unavailable)}</p>"
    keys = [key for key in MOTOR_COLUMNS if key in views.motors[0]]
    head = "".join(f"<th>{html.escape(MOTOR_COLUMNS[k][0])}</th>" for k in keys)
    rows = "".join(
        f"<tr><td>{row['leg']}</td><td>{MOTOR_NAMES[row['motor']]}</td>"
        + "".join(f"<td>{MOTOR_COLUMNS[k][1].format(row[k])}</td>" for k in keys)
        + "</tr>"
        for row in views.motors
    )
    return (
        f"<p>The eight slider motors over one period at v = {views.design.gait.v:.4g} m/s (efficiency 1).</p>"
        f'<table class="motors"><tr><th>leg</th><th>motor</th>{head}</tr>{rows}</table>'
    )


__all__ = ["Explorer", "motor_html", "slopes_html", "summary_html"]
