"""``quadsym.Split``: the friction split's options as one value (docs/model.md,
"Friction split" and "Friction the feet can supply").

Every study takes it as ``split=``, or the same options as keywords
(``criterion=``, ``stiffness=``, ``lateral=``, ``mu=``); ``chosen_split`` turns either
form into one ``Split``, and ``Split.terms`` into the bundle the kernels take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from quadsym.dynamics.engine import solver_options
from quadsym.dynamics.forces import SplitTerms
from quadsym.model.inputs import short

DEFAULT_CRITERION = "motor-power"
DEFAULT_STIFFNESS = (1.0, 1.0)


@dataclass(frozen=True)
class Split:
    """How the friction the whole-robot equations leave free is chosen.

    criterion: "motor-power" (the paper's), "all-motor-power", "actuator-force",
    "foot-force" or "friction-ratio" (README, "Friction split"); stiffness: the
    (normal, tangential) weights of foot-force; lateral: model friction F_y across
    the walking direction and the sum F_y equation.

    mu: the feet's friction coefficient, or None for unbounded friction (the paper's
    assumption).  With mu the criterion is minimised subject to |F_i| <= mu N_i at
    every support foot; where no split satisfies every cone, the split returned is
    the one that needs the least mu there, and ``Result.slipping`` marks the points.
    """

    criterion: str = DEFAULT_CRITERION
    stiffness: tuple = DEFAULT_STIFFNESS
    lateral: bool = False
    mu: float | None = None

    def __post_init__(self):
        terms = solver_options(self.criterion, self.stiffness, self.lateral, self.mu)
        object.__setattr__(self, "stiffness", tuple(float(weight) for weight in self.stiffness))
        object.__setattr__(self, "lateral", bool(terms.lateral))
        object.__setattr__(self, "mu", None if self.mu is None else float(terms.mu))

    @property
    def terms(self) -> SplitTerms:
        """The split as the kernels take it."""
        return solver_options(self.criterion, self.stiffness, self.lateral, self.mu)


def chosen_split(split=None, criterion=DEFAULT_CRITERION, stiffness=DEFAULT_STIFFNESS, lateral=False, mu=None) -> Split:
    """The split a study was given: ``split`` itself, or a Split of the keywords
    (giving both, with any keyword changed from its default, is refused)."""
    if split is None:
        return Split(criterion, stiffness, lateral, mu)
    if not isinstance(split, Split):
        raise ValueError(f"split must be a quadsym.Split, got {short(split)}")
    keywords_changed = (
        criterion != DEFAULT_CRITERION or not _same_stiffness(stiffness) or lateral is not False or mu is not None
    )
    if keywords_changed:
        raise ValueError(
            "give the friction split either as split=quadsym.Split(...) or as the keywords "
            "criterion=, stiffness=, lateral=, mu=, not both"
        )
    return split


def _same_stiffness(stiffness) -> bool:
    try:
        return tuple(stiffness) == DEFAULT_STIFFNESS
    except TypeError:
        return False


def mu_text(mu) -> str:
    """mu in words for output: the value, or "unbounded"."""
    return "unbounded" if mu is None or math.isinf(mu) else f"{mu:g}"
