"""Stepped ground (docs/model.md, "Steps and stairs"): horizontal treads between
vertical risers, and the body's height profile over them.

World frame: X along the walking direction, Z up; the body's origin C is at
X_C = v t and stays level.  An edge at X_j with rise Delta_j (> 0 up) raises the
tread from X_j on: z_g(X) = sum_j Delta_j [X >= X_j] (a foot exactly on an edge
stands on the upper side).  The body follows the treads with a C2 blend of each
edge over the ramp length R centred on it:
z_b(X_C) = sum_j Delta_j sigma((X_C - X_j + R/2) / R).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from quadsym.model.inputs import real

# Bounds on a ground's size and numbers: a flight of stairs has tens of edges.
MAX_EDGES = 1000
MAX_RISE = 10.0  # [m] per edge, beyond any leg's reach
MAX_EXTENT = 1e6  # [m], |X| of an edge, tread and ramp lengths


def smoothstep(s):
    """(sigma, sigma', sigma'') of sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 on [0, 1], 0
    before and 1 after: C2, so the body's vertical acceleration never jumps.
    Floats or arrays."""
    s = np.clip(s, 0.0, 1.0)
    value = s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
    first = 30.0 * s * s * (1.0 - s) * (1.0 - s)
    second = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return value, first, second


@dataclass(frozen=True)
class Ground:
    """Treads between vertical risers: ``steps`` = ((X_1, rise_1), (X_2, rise_2), ...)
    edges at world X_j [m] with rises [m] (> 0 up, < 0 down), in any order.

    ramp: the length R [m] over which the body's height blends across an edge;
    None takes 2 b + l, the distance between the front and rear feet's stroke
    centres.  edge_margin [m]: a foothold nearer an edge than this is warned about.
    With no edges, or edges of zero rise, the ground is flat and every output is
    that of flat ground, bit for bit.
    """

    steps: tuple = ()
    ramp: float | None = None
    edge_margin: float = 0.02

    def __post_init__(self):
        object.__setattr__(self, "steps", ground_steps(self.steps))
        if self.ramp is not None:
            ramp = real("Ground.ramp", self.ramp)
            if not 0.0 < ramp <= MAX_EXTENT:
                raise ValueError(f"Ground.ramp must be > 0 and at most {MAX_EXTENT:g} m (or None), got {ramp!r}")
            object.__setattr__(self, "ramp", ramp)
        margin = real("Ground.edge_margin", self.edge_margin)
        if not 0.0 <= margin <= MAX_EXTENT:
            raise ValueError(f"Ground.edge_margin must be >= 0 and at most {MAX_EXTENT:g} m, got {margin!r}")
        object.__setattr__(self, "edge_margin", margin)

    @classmethod
    def stairs(
        cls, rise: float, tread: float, count: int, start: float = 1.5, ramp=None, edge_margin: float = 0.02
    ) -> Ground:
        """A flight of ``count`` steps of ``rise`` [m] (< 0 down), the first edge at
        ``start`` [m] and the next ones every ``tread`` [m]."""
        rise, tread, start = real("stairs rise", rise), real("stairs tread", tread), real("stairs start", start)
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= MAX_EDGES:
            raise ValueError(f"stairs count must be a whole number from 1 to {MAX_EDGES}, got {count!r}")
        if not 0.0 < tread <= MAX_EXTENT:
            raise ValueError(f"stairs tread must be > 0 and at most {MAX_EXTENT:g} m, got {tread!r}")
        return cls(tuple((start + j * tread, rise) for j in range(int(count))), ramp, edge_margin)

    @property
    def stairs_shape(self) -> tuple | None:
        """(rise, tread, count, start) of a uniform flight (every edge the same rise,
        evenly spaced; one edge is a flight of one, tread None), or None."""
        if not self.steps:
            return None
        rises = {rise for _, rise in self.steps}
        if len(rises) != 1:
            return None
        edges = self.edges
        start, rise = float(edges[0]), float(self.steps[0][1])
        if edges.size == 1:
            return rise, None, 1, start
        spacing = np.diff(edges)
        tread = float((edges[-1] - edges[0]) / (edges.size - 1))
        if np.max(np.abs(spacing - tread)) > 1e-9 * max(abs(tread), 1.0):
            return None
        return rise, tread, int(edges.size), start

    @property
    def edges(self) -> np.ndarray:
        """(m,) the edges' world X [m], increasing."""
        return np.array([x for x, _ in self.steps], dtype=np.float64)

    @property
    def rises(self) -> np.ndarray:
        """(m,) each edge's rise [m]."""
        return np.array([rise for _, rise in self.steps], dtype=np.float64)

    @property
    def flat(self) -> bool:
        """No edge with a rise: the solve is flat ground's, bit for bit."""
        return all(rise == 0.0 for _, rise in self.steps)

    @property
    def total_rise(self) -> float:
        """The sum of the rises [m]: the height gained over the whole ground."""
        return float(sum(rise for _, rise in self.steps))

    def ramp_length(self, robot) -> float:
        """R [m]: the given ramp, or 2 b + l."""
        return float(self.ramp) if self.ramp is not None else 2.0 * robot.b + robot.l

    def tread_height(self, X) -> np.ndarray:
        """z_g(X) [m]: the tread under world X (the upper side on an edge)."""
        X = np.asarray(X, dtype=np.float64)
        height = np.zeros_like(X)
        for edge, rise in self.steps:
            height = height + np.where(X >= edge, rise, 0.0)
        return height

    def body_height(self, X_C, robot) -> tuple:
        """(z_b, dz_b/dX, d2z_b/dX2) at body positions X_C [m]: the body's height above
        its flat-ground height and its derivatives along X."""
        X_C = np.asarray(X_C, dtype=np.float64)
        ramp = self.ramp_length(robot)
        height, slope, curvature = np.zeros_like(X_C), np.zeros_like(X_C), np.zeros_like(X_C)
        for edge, rise in self.steps:
            value, first, second = smoothstep((X_C - edge + 0.5 * ramp) / ramp)
            height = height + rise * value
            slope = slope + rise * first / ramp
            curvature = curvature + rise * second / (ramp * ramp)
        return height, slope, curvature

    @property
    def text(self) -> str:
        """The ground in words, for titles and file metadata: 'steps 1.5:0.03, 1.8:0.03'."""
        if not self.steps:
            return "flat"
        edges = ", ".join(f"{x:g}:{rise:g}" for x, rise in self.steps)
        ramp = "" if self.ramp is None else f", ramp {self.ramp:g} m"
        return f"steps {edges}{ramp}"


def ground_steps(steps) -> tuple:
    """The edges as a tuple of (X, rise) float pairs sorted by X, checked: finite,
    distinct X, at most MAX_EDGES."""
    try:
        pairs = [tuple(pair) for pair in steps]
    except TypeError:
        raise ValueError(f"Ground.steps must be a sequence of (X, rise) pairs, got {steps!r}") from None
    if len(pairs) > MAX_EDGES:
        raise ValueError(f"Ground.steps holds {len(pairs)} edges; at most {MAX_EDGES}")
    checked = []
    for pair in pairs:
        if len(pair) != 2:
            raise ValueError(f"Ground.steps must be a sequence of (X, rise) pairs, got the entry {pair!r}")
        x, rise = real("Ground.steps X", pair[0]), real("Ground.steps rise", pair[1])
        if not abs(x) <= MAX_EXTENT:
            raise ValueError(f"Ground.steps X must lie within +-{MAX_EXTENT:g} m, got {x!r}")
        if not abs(rise) <= MAX_RISE:
            raise ValueError(f"Ground.steps rise must lie within +-{MAX_RISE:g} m, got {rise!r} at X = {x:g} m")
        checked.append((x, rise))
    checked.sort()
    for (first, _), (second, _) in zip(checked, checked[1:]):
        if first == second:
            raise ValueError(f"Ground.steps has two edges at X = {first:g} m: give one edge with the summed rise")
    return tuple(checked)


class Foothold(NamedTuple):
    """One stance: the leg, the touch-down time [s] and where the foot stands, world X and Z [m]."""

    leg: str
    t: float
    X: float
    Z: float


class SwingClearance(NamedTuple):
    """One swing: the leg, lift-off and touch-down times [s], and the foot's smallest
    height [m] above the treads and risers it passes (< 0: it would hit them), at
    time ``t_lowest`` [s] and world X ``X_lowest`` [m]."""

    leg: str
    t_lift: float
    t_land: float
    clearance: float
    t_lowest: float
    X_lowest: float


def edge_distance(ground: Ground, X) -> np.ndarray:
    """Distance [m] of world X to the nearest edge with a rise (inf without one)."""
    X = np.asarray(X, dtype=np.float64)
    edges = np.array([x for x, rise in ground.steps if rise != 0.0])
    if edges.size == 0:
        return np.full_like(X, math.inf)
    return np.min(np.abs(X[..., None] - edges), axis=-1)
