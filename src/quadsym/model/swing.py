"""Swing-leg laws (docs/model.md, "Gait"): the horizontal slider x_D(s) and the
foot height H f(s/T) of the leg in the air, s being the time since lift-off.

Horizontal laws, by name (``Gait.swing_x``):
- ``paper``: eq 14, x_D(s) = sum_{n=1..3} A_(2n-1) sin(n pi s / 2T) + A_(2n) cos(n pi s / 2T),
  x_D itself being the series, exactly as eqs 13, 15 and 16 print it;
- ``quintic``: the minimum-jerk polynomial x_D(s) = sum_{n=0..5} c_n (s/T)^n.
Both take their six coefficients from the six eq-13 conditions: position, rate
and acceleration at lift-off and touch-down equal the support legs' values.

Vertical laws (``Gait.swing_z``): the foot rises H f(u) above the ground, u = s/T,
f a polynomial given by its coefficients (c0, c1, ...) or by a name below.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.model.inputs import real, short

# Horizontal law name -> id used inside the kernels.
PAPER_SERIES = 0
QUINTIC = 1
SWING_X_LAWS = {"paper": PAPER_SERIES, "quintic": QUINTIC}

# f(u) of the named vertical laws, as coefficients of 1, u, u^2, ...
# quartic (eq 17.1): 16 u^2 (1 - u)^2.  septic: u^3 (1 - u)^4, peak (3/7)^3 (4/7)^4 = 6912/823543 at u = 3/7.
_SEPTIC_SCALE = 823543.0 / 6912.0
SWING_Z_LAWS = {
    "quartic": (0.0, 0.0, 16.0, -32.0, 16.0),
    "septic": tuple(c * _SEPTIC_SCALE for c in (0.0, 0.0, 0.0, 1.0, -4.0, 6.0, -4.0, 1.0)),
}
# Each condition on a custom f holds to this absolute tolerance.
LAW_TOLERANCE = 1e-9
MAX_SWING_Z_TERMS = 32


def _boundary_matrix(basis_derivative, end: float) -> np.ndarray:
    """Rows: value, first and second derivative at 0 and at ``end`` of six basis functions."""
    return np.array([[basis_derivative(n, r, x) for n in range(6)] for x in (0.0, end) for r in range(3)])


def _fourier(n: int, r: int, x: float) -> float:
    """d^r/dx^r of the eq-14 basis sin x, cos x, sin 2x, cos 2x, sin 3x, cos 3x."""
    harmonic = n // 2 + 1
    phase = (0.0 if n % 2 == 0 else math.pi / 2.0) + r * math.pi / 2.0  # d/dx sin = sin(. + pi/2)
    return harmonic**r * math.sin(harmonic * x + phase)


def _monomial(n: int, r: int, u: float) -> float:
    """d^r/du^r of u^n."""
    if r > n:
        return 0.0
    return math.perm(n, r) * u ** (n - r)


# The eq-13 system in each law's own variable (x = pi s / 2T, u = s / T), where it
# does not depend on T; its inverse maps the six conditions to the coefficients.
CONDITIONS_TO_COEFFICIENTS = {
    PAPER_SERIES: np.linalg.inv(_boundary_matrix(_fourier, math.pi / 2.0)),
    QUINTIC: np.linalg.inv(_boundary_matrix(_monomial, 1.0)),
}


def swing_x_coefficients(law: str, T, start, end) -> np.ndarray:
    """The six coefficients of horizontal law ``law`` for swings of duration T [s].

    start, end: (x_D [m], rate [m/s], acceleration [m/s^2]) at lift-off and at
    touch-down.  Arrays broadcast: T of shape (n,) and start/end of shape (3, n)
    give (n, 6).
    """
    law_id = SWING_X_LAWS[law]
    T = np.asarray(T, dtype=np.float64)
    # d/ds = (1 / unit) d/dvariable
    unit = 2.0 * T / math.pi if law_id == PAPER_SERIES else T
    x0, r0, a0 = (np.asarray(v, dtype=np.float64) for v in start)
    x1, r1, a1 = (np.asarray(v, dtype=np.float64) for v in end)
    conditions = np.stack(np.broadcast_arrays(x0, r0 * unit, a0 * unit**2, x1, r1 * unit, a1 * unit**2), axis=-1)
    rows = np.ascontiguousarray(conditions.reshape(-1, 6))
    coefficients = coefficients_from_conditions(CONDITIONS_TO_COEFFICIENTS[law_id], rows)
    return coefficients.reshape(conditions.shape)


def basis_values(law_id: int, u) -> np.ndarray:
    """The six basis functions of a horizontal law (rows) at u = s / T, in the order its
    coefficients multiply them: eq 14's harmonics sin x, cos x, ..., cos 3x of
    x = pi u / 2 (``_fourier``), or the monomials u^n (``_monomial``)."""
    u = np.asarray(u, dtype=np.float64)
    if law_id == PAPER_SERIES:
        x = 0.5 * math.pi * u
        return np.array([np.sin((n // 2 + 1) * x + (0.0 if n % 2 == 0 else 0.5 * math.pi)) for n in range(6)])
    return np.array([u**n for n in range(6)])


def coefficients_from_conditions(matrix: np.ndarray, conditions: np.ndarray) -> np.ndarray:
    """The coefficients (n, 6) of the swings with boundary conditions (n, 6): each row
    times matrix transposed, summed a column at a time.  The batch kernels compile this
    same function, so a sweep and a solve build the same laws; and unlike a BLAS
    product, its rounding does not depend on the machine."""
    coefficients = np.zeros((conditions.shape[0], matrix.shape[0]))
    for column in range(matrix.shape[1]):
        coefficients = coefficients + np.outer(conditions[:, column], matrix[:, column])
    return coefficients


def swing_z_coefficients(law) -> tuple:
    """f(u) of a vertical law, by name or as coefficients (c0, c1, ...), checked.

    Raises ValueError naming the first broken condition: f(0) = f(1) = 0,
    f'(0) = f'(1) = 0, f >= 0 on [0, 1] and max f = 1 (so H is the peak height).
    """
    if isinstance(law, str):
        if law not in SWING_Z_LAWS:
            raise ValueError(
                f"Gait.swing_z must be one of {', '.join(SWING_Z_LAWS)} or polynomial coefficients "
                f"(c0, c1, ...), got {short(law)}"
            )
        return SWING_Z_LAWS[law]
    if isinstance(law, np.ndarray):
        law = law.tolist() if law.ndim == 1 else law
    if not isinstance(law, (list, tuple)):
        raise ValueError(f"Gait.swing_z must be a law name or a sequence of coefficients, got {short(law)}")
    coefficients = [real(f"Gait.swing_z[{j}]", c) for j, c in enumerate(law)]
    if not 2 <= len(coefficients) <= MAX_SWING_Z_TERMS:
        raise ValueError(
            f"Gait.swing_z must have 2 to {MAX_SWING_Z_TERMS} coefficients (c0, c1, ...), got {len(coefficients)}"
        )
    check_height_law(coefficients)
    return tuple(coefficients)


def check_height_law(coefficients) -> None:
    """Raise ValueError unless f(u) = sum c_j u^j is a valid foot-height law on [0, 1]."""
    c = np.asarray(coefficients, dtype=np.float64)
    j = np.arange(c.size)
    derivative = c[1:] * j[1:]
    conditions = (
        ("f(0) = 0 (the foot lifts off from the ground)", c[0]),
        ("f(1) = 0 (the foot touches down on the ground)", c.sum()),
        ("f'(0) = 0 (lift-off without vertical speed)", derivative[0] if derivative.size else 0.0),
        ("f'(1) = 0 (touch-down without vertical speed)", derivative.sum()),
    )
    for condition, value in conditions:
        if abs(value) > LAW_TOLERANCE:
            raise ValueError(f"Gait.swing_z: the height law f(u) = sum c_j u^j needs {condition}, got {value:.6g}")
    lowest, highest = polynomial_range(c)
    if lowest < -LAW_TOLERANCE:
        raise ValueError(
            f"Gait.swing_z: the height law needs f(u) >= 0 on [0, 1] (the foot stays above the ground), "
            f"got a minimum of {lowest:.6g}"
        )
    if abs(highest - 1.0) > LAW_TOLERANCE:
        raise ValueError(
            f"Gait.swing_z: the height law needs max f = 1 on [0, 1] (so the clearance H is the peak "
            f"height), got {highest:.12g}; divide the coefficients by it"
        )


def polynomial_range(coefficients) -> tuple[float, float]:
    """(min, max) of sum c_j u^j over [0, 1]: at the ends and the real roots of the derivative."""
    c = np.asarray(coefficients, dtype=np.float64)
    candidates = [0.0, 1.0]
    derivative = (c[1:] * np.arange(1, c.size))[::-1]  # highest power first, for np.roots
    nonzero = np.flatnonzero(derivative)
    if nonzero.size:
        roots = np.roots(derivative[nonzero[0] :])
        candidates += [float(r.real) for r in roots if abs(r.imag) <= 1e-7 and 0.0 <= r.real <= 1.0]
    # A dense grid guards against roots np.roots places poorly (multiple roots).
    values = np.polynomial.polynomial.polyval(np.concatenate([candidates, np.linspace(0.0, 1.0, 2001)]), c)
    return float(values.min()), float(values.max())


def swing_z_label(law) -> str:
    """The law's name, or its coefficients as the command line takes them."""
    return law if isinstance(law, str) else ",".join(f"{c:g}" for c in law)
