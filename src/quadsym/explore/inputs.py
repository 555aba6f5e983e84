"""The explorer's inputs: one per design field, grouped as a designer thinks of the
machine, each with its message line beside it.

An input reads its widget into the value the API takes (``read``, which raises the
API's own ValueError for a bad entry) and shows a design's value (``show``).  The
numbers are typed as text and read like a link's, so any value, inf included,
reads back exactly; the gait's main knobs are sliders, each with a box beside it that
takes a typed value (10, not the 10.10 a drag lands on)."""

from __future__ import annotations

import html
import math

import panel as pn
import param

from quadsym.dynamics.criteria import CRITERIA
from quadsym.model.gait import swing_order
from quadsym.model.gait_fields import GAIT_FIELD_TABLE, GAIT_FIELDS
from quadsym.model.inputs import short
from quadsym.model.robot import FIELD_UNITS, LEGS, MASS_FIELDS, PER_LEG_FIELDS
from quadsym.model.swing import SWING_X_LAWS, SWING_Z_LAWS
from quadsym.present.links import GROUND_DEFAULTS, field_text, field_value, ground_text

# The robot's fields by group (every Robot field once; tests/test_explore.py checks).
ROBOT_GROUPS = (
    ("Body", ("m", "g", "l", "b", "h", "z_D")),
    ("Leg geometry", ("L1", "L2", "phi_slack", "x_stroke", "z_stroke")),
    ("Masses", MASS_FIELDS),
    ("Per leg: hinges and ranges (B1, B2, B3, B4)", PER_LEG_FIELDS),
)
# The gait's inputs, sliders, degree fields and labels are the gait-field table's.
GAIT_INPUTS = tuple(field.name for field in GAIT_FIELD_TABLE)
SPLIT_INPUTS = ("criterion", "stiffness", "lateral", "mu")
# Stepped ground (Gait.ground): the edges as typed in a link, its ramp and edge margin.
GROUND_INPUTS = tuple(GROUND_DEFAULTS)
# Sliders: (start, end, step) in the shown unit (degrees for a degree field).
SLIDERS = {field.name: field.slider for field in GAIT_FIELD_TABLE if field.slider is not None}
DEGREES = tuple(field.name for field in GAIT_FIELD_TABLE if field.degrees)
LABELS = {
    **{field.name: field.label for field in GAIT_FIELD_TABLE},
    "criterion": "friction split criterion",
    "stiffness": "foot stiffness (normal, tangential)",
    "lateral": "lateral friction",
    "mu": "feet's friction coefficient mu (empty: unbounded)",
    "ground": "steps X:RISE, X:RISE [m] (empty: flat)",
    "ramp": "ramp R [m] (empty: 2 b + l)",
    "edge_margin": "edge margin [m]",
}
DESCRIPTIONS = {
    "ground": "edges at world X [m] with their rises [m] (> 0 up, < 0 down), e.g. 1.55:0.03, 2.0:-0.03; "
    "needs slope = bank = 0 and a = 0",
    "ramp": "the length [m] over which the body's height blends across an edge; empty: 2 b + l",
    "edge_margin": "a foothold nearer an edge than this [m] is warned about",
}
CUSTOM = "custom"
WIDTH = 300
# A slider's typed-value box [px]; the slider takes the rest of the width.
TYPED_WIDTH = 80


def label(name: str) -> str:
    unit = FIELD_UNITS.get(name)
    return LABELS.get(name, f"{name} [{unit}]" if unit else name)


class FieldInput:
    """One field's widget(s) and its message line."""

    def __init__(self, name: str):
        self.name = name
        self.dragged = False  # a slider moving, not yet let go
        self.message = pn.pane.HTML("", css_classes=["field-message"], name=f"message-{name}", visible=False)
        self.widgets = self._build()
        self.panel = pn.Column(*self._layout(), self.message, margin=(0, 0, 4, 0))

    # --- what each kind of field looks like -------------------------------------------
    def _build(self) -> list:
        name = self.name
        widgets = self._widgets()
        if name in GAIT_FIELDS:  # the gait table's description and bounds as the tooltip
            field = GAIT_FIELDS[name]
            widgets[0].description = f"{field.description}" + (f"; {field.bounds}" if field.bounds else "")
        if name in DESCRIPTIONS:
            widgets[0].description = DESCRIPTIONS[name]
        return widgets

    def _widgets(self) -> list:
        name = self.name
        if name in SLIDERS:
            start, end, step = SLIDERS[name]
            slider = pn.widgets.FloatSlider(
                label=label(name),
                start=start,
                end=end,
                step=step,
                width=WIDTH - TYPED_WIDTH - 10,
                css_classes=[f"input-{name}"],
            )
            typed = pn.widgets.FloatInput(
                label="value", step=step, width=TYPED_WIDTH, css_classes=[f"typed-{name}"], align="end"
            )
            slider.param.watch(lambda event: setattr(typed, "value", event.new), "value")
            typed.param.watch(lambda event: self._typed(event.new), "value")
            return [slider, typed]
        if name in PER_LEG_FIELDS:
            return [pn.widgets.TextInput(label=leg, width=68, css_classes=[f"input-{name}-{leg}"]) for leg in LEGS]
        if name == "swing_z":
            return [
                pn.widgets.Select(
                    label=label(name), options=[*SWING_Z_LAWS, CUSTOM], width=WIDTH, css_classes=["input-swing_z"]
                ),
                pn.widgets.TextInput(label="coefficients c0, c1, ... of f(s/T)", width=WIDTH, visible=False),
            ]
        if name in ("swing_x", "criterion"):
            options = list(SWING_X_LAWS) if name == "swing_x" else list(CRITERIA)
            return [pn.widgets.Select(label=label(name), options=options, width=WIDTH, css_classes=[f"input-{name}"])]
        if name == "lateral":
            return [pn.widgets.Checkbox(label=label(name), width=WIDTH)]
        return [pn.widgets.TextInput(label=label(name), width=WIDTH, css_classes=[f"input-{name}"])]

    def _typed(self, value) -> None:
        """A value typed beside a slider: the slider goes there, as if let go there."""
        slider = self.widgets[0]
        if value is None or not math.isfinite(value):  # an emptied box: back to the slider's value
            self.widgets[1].value = slider.value
            return
        if value == slider.value:  # the slider's own value, shown in the box
            return
        slider.start, slider.end = min(slider.start, value), max(slider.end, value)
        with param.edit_constant(slider):  # value_throttled is the browser's, read-only elsewhere
            slider.param.update(value=value, value_throttled=value)

    def _layout(self) -> list:
        if self.name in SLIDERS:
            return [pn.Row(*self.widgets, margin=0)]
        if self.name in PER_LEG_FIELDS:
            return [pn.pane.HTML(f"<b>{label(self.name)}</b>", margin=(4, 5, 0, 5)), pn.Row(*self.widgets)]
        return self.widgets

    def watch(self, callback, settled=None) -> None:
        """callback(name) on every change; for a slider, settled() once it is let go."""
        if self.name in SLIDERS:  # first, so that the callback knows
            slider = self.widgets[0]
            slider.param.watch(lambda _event: setattr(self, "dragged", slider.value != slider.value_throttled), "value")
            if settled is not None:
                slider.param.watch(lambda _event: settled(), "value_throttled")
        # A slider's typed box reaches the callback through the slider.
        watched = self.widgets[:1] if self.name in SLIDERS else self.widgets
        for widget in watched:
            widget.param.watch(lambda _event: callback(self.name), "value")

    # --- reading and showing ------------------------------------------------------------
    def read(self):
        """The value the API takes; ValueError (the API's message) for a bad entry."""
        value = self._entered()
        return math.radians(value) if self.name in DEGREES else value

    def _entered(self):
        """The value as entered, in the unit shown (degrees for a degree field)."""
        name, widgets = self.name, self.widgets
        if name in SLIDERS:
            return float(widgets[0].value)
        if name in PER_LEG_FIELDS:
            return tuple(_number(f"{name} of {leg}", widget.value) for leg, widget in zip(LEGS, widgets))
        if name == "swing_z":
            if widgets[0].value != CUSTOM:
                return widgets[0].value
            return field_value(name, widgets[1].value.replace(" ", ""))
        if name in ("swing_x", "criterion", "lateral"):
            return widgets[0].value
        if name == "order":
            return swing_order(widgets[0].value)
        if name == "ground":  # an empty box: flat ground
            text = widgets[0].value.replace(" ", "")
            return field_value(name, text) if text else None
        return field_value(name, widgets[0].value.replace(" ", ""))

    def show(self, value) -> None:
        """Set the widgets to a design's value (the caller keeps callbacks quiet)."""
        self._enter(math.degrees(value) if self.name in DEGREES else value)

    def _enter(self, shown) -> None:
        """Set the widgets to a value in the unit shown."""
        name, widgets = self.name, self.widgets
        if name in SLIDERS:
            start, end, _ = SLIDERS[name]
            widgets[0].start, widgets[0].end = min(start, shown), max(end, shown)
            widgets[0].value = shown
            widgets[1].value = shown
        elif name in PER_LEG_FIELDS:
            for widget, item in zip(widgets, shown):
                widget.value = field_text(float(item))
        elif name == "swing_z":
            custom = not isinstance(shown, str)
            widgets[0].value = CUSTOM if custom else shown
            widgets[1].visible = custom
            if custom:
                widgets[1].value = field_text(tuple(shown))
        elif name in ("swing_x", "criterion", "lateral"):
            widgets[0].value = shown
        elif name == "ground":
            widgets[0].value = "" if shown is None else ground_text(shown).replace(",", ", ")
        else:
            widgets[0].value = field_text(shown)

    def tell(self, text: str) -> None:
        """Show a one-line message beside the field ('' clears it)."""
        self.message.object = f'<span class="field-error">{html.escape(text)}</span>' if text else ""
        self.message.visible = bool(text)
        if self.name == "swing_z":
            self.widgets[1].visible = self.widgets[0].value == CUSTOM


def _number(name: str, text: str) -> float:
    try:
        return float(text.strip())
    except ValueError:
        raise ValueError(f"{name} expects a number, got {short(text)}") from None


def field_inputs() -> dict:
    """An input for every field of a design, by field name (``show`` sets their values)."""
    names = [name for _, group in ROBOT_GROUPS for name in group] + [*GAIT_INPUTS, *GROUND_INPUTS, *SPLIT_INPUTS]
    return {name: FieldInput(name) for name in names}


__all__ = [
    "DEGREES",
    "GAIT_INPUTS",
    "GROUND_INPUTS",
    "ROBOT_GROUPS",
    "SLIDERS",
    "SPLIT_INPUTS",
    "FieldInput",
    "field_inputs",
]
