"""The integration rule over the phases of a gait: composite Gauss-Legendre, with no
node on a phase boundary, where the forces jump (motor work, energy, sweep scalars)."""

from __future__ import annotations

import functools

import numpy as np

# Composite Gauss-Legendre rule per phase: panels x nodes per panel.
PANELS_PER_PHASE = 32
NODES_PER_PANEL = 8


@functools.lru_cache(maxsize=8)
def unit_rule(panels: int = PANELS_PER_PHASE, nodes: int = NODES_PER_PANEL) -> tuple[np.ndarray, np.ndarray]:
    """Nodes in (0, 1) and weights of the composite Gauss-Legendre rule over one phase."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    edges = np.linspace(0.0, 1.0, panels + 1)
    half = 0.5 * np.diff(edges)
    middle = 0.5 * (edges[1:] + edges[:-1])
    return (middle[:, None] + half[:, None] * x).ravel(), (half[:, None] * w).ravel()


def quadrature(plan, panels: int = PANELS_PER_PHASE, nodes: int = NODES_PER_PANEL):
    """(times, weights) of the composite Gauss-Legendre rule over each of the four phases;
    with four feet down over each phase's two parts, the swing and four feet down (the
    forces jump at the touch-down between them)."""
    u, w = unit_rule(panels, nodes)
    durations = plan.phase_T[:4, None]
    if not plan.four_feet:
        return (plan.phase_start[:4, None] + durations * u).ravel(), (durations * w).ravel()
    swing = plan.swing_T[:4, None]
    rest = durations - swing
    starts = plan.phase_start[:4, None]
    times = np.concatenate([starts + swing * u, starts + swing + rest * u], axis=1)
    weights = np.concatenate([swing * w, rest * w], axis=1)
    return times.ravel(), weights.ravel()
