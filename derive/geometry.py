"""Symbols and closed-form geometry of one pantograph leg (docs/model.md, "Mechanism").

Everything is expressed in the body frame C-xyz.  The leg is driven by two
slider inputs: ``x`` = x_D (horizontal slider S_ix) and ``z`` = z_A
(vertical slider S_iz).  The leg-plane angle phi and the bar angles alpha,
beta are kept as *intermediate symbols*; their closed forms live in
``angle_definitions`` so that the positions below stay short.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

# Slider inputs and their time derivatives, in argument order.
x, xd, xdd = sp.symbols("x xd xdd", real=True)
z, zd, zdd = sp.symbols("z zd zdd", real=True)
SLIDER_INPUTS = (x, xd, xdd, z, zd, zdd)

# Runtime constants of one leg (hinge coordinates, slider offsets) and of the robot.
x_A, y_A, y_D, z_D, d9, d10 = sp.symbols("x_A y_A y_D z_D d9 d10", real=True)
L1, L2 = sp.symbols("L1 L2", positive=True)
LEG_MASSES = sp.symbols("m1:11", nonnegative=True)  # m1 .. m10
# Gravity in the body frame is (-a_g, g_y, -g) + body acceleration terms: a_C carries the body's
# acceleration plus the slope's share of gravity along x, g the share along -z, and g_y the
# bank's share along y (docs/model.md, "Slopes").
g, a_C, g_y = sp.symbols("g a_C g_y", real=True)
LEG_CONSTANTS = (x_A, y_A, y_D, z_D, d9, d10, L1, L2, *LEG_MASSES, g, a_C, g_y)

# Intermediate angle symbols: leg-plane angle phi and in-plane bar angles.
phi, alpha, beta = sp.symbols("phi alpha beta", real=True)
ANGLES = (phi, alpha, beta)

# Their sines and cosines, computed algebraically (square roots only): the
# kernels never call a trigonometric function.
sin_phi, cos_phi, sin_alpha, cos_alpha, sin_beta, cos_beta = sp.symbols(
    "sin_phi cos_phi sin_alpha cos_alpha sin_beta cos_beta", real=True
)
TRIG_SYMBOLS = {
    sp.sin(phi): sin_phi,
    sp.cos(phi): cos_phi,
    sp.sin(alpha): sin_alpha,
    sp.cos(alpha): cos_alpha,
    sp.sin(beta): sin_beta,
    sp.cos(beta): cos_beta,
}
rho, ad_length, sin_sigma1, cos_sigma1, sin_sigma2, cos_sigma2 = sp.symbols(
    "rho ad_length sin_sigma1 cos_sigma1 sin_sigma2 cos_sigma2", real=True
)
# Reciprocals shared by every quotient that needs them (a division costs the
# kernels several multiplications' time): 1/rho and 1/|AD| from one division,
# and 1/sin(beta - alpha), the angle partials' denominator.
inverse_rho_ad, inverse_rho, inverse_ad, inverse_spread = sp.symbols(
    "inverse_rho_ad inverse_rho inverse_ad inverse_spread", real=True
)
# rho^2 and sin(beta - alpha) as they appear in the differentiated expressions.
RHO_SQUARED = (x - x_A) ** 2 + (y_D - y_A) ** 2
SPREAD = cos_alpha * sin_beta - cos_beta * sin_alpha

i_hat = sp.Matrix([1, 0, 0])
j_hat = sp.Matrix([0, 1, 0])
k_hat = sp.Matrix([0, 0, 1])

# Pantograph ratio k = (L1 + L2) / L1.


def angle_definitions() -> list[tuple[sp.Symbol, sp.Expr]]:
    """Closed-form angles from the slider positions (paper eqs 1-4).

    sigma1 = asin(|AD| / 2 L1) and sigma2 = atan((z_A - z_D) / rho) enter only
    through their sines and cosines; alpha = sigma2 - sigma1 and
    beta = sigma2 + sigma1 then follow by the angle-sum formulas.
    """
    dx = x - x_A
    dy = y_D - y_A
    dz = z - z_D
    return [
        (rho, sp.sqrt(dx**2 + dy**2)),
        (ad_length, sp.sqrt(rho**2 + dz**2)),
        (inverse_rho_ad, 1 / (rho * ad_length)),
        (inverse_rho, ad_length * inverse_rho_ad),
        (inverse_ad, rho * inverse_rho_ad),
        (sin_sigma1, ad_length / (2 * L1)),
        (cos_sigma1, sp.sqrt(1 - sin_sigma1**2)),  # sigma1 in [0, pi/2]
        (sin_sigma2, dz * inverse_ad),
        (cos_sigma2, rho * inverse_ad),  # sigma2 in (-pi/2, pi/2)
        (cos_phi, dx * inverse_rho),
        (sin_phi, dy * inverse_rho),
        (sin_alpha, sin_sigma2 * cos_sigma1 - cos_sigma2 * sin_sigma1),
        (cos_alpha, cos_sigma2 * cos_sigma1 + sin_sigma2 * sin_sigma1),
        (sin_beta, sin_sigma2 * cos_sigma1 + cos_sigma2 * sin_sigma1),
        (cos_beta, cos_sigma2 * cos_sigma1 - sin_sigma2 * sin_sigma1),
        (inverse_spread, 1 / SPREAD),
    ]


def share_reciprocals(expr):
    """expr with powers 1/rho^2k and 1/sin(beta - alpha)^k written through the shared
    reciprocals (inverse_rho, inverse_spread): the same value, without its divisions."""

    def rewrite(power):
        if power.base == RHO_SQUARED:
            return inverse_rho ** (-2 * power.exp)
        return inverse_spread ** (-power.exp)

    def shared(e):
        return e.is_Pow and e.exp.is_negative and e.exp.is_integer and e.base in (RHO_SQUARED, SPREAD)

    return expr.replace(shared, rewrite)


def angle_values() -> list[tuple[sp.Symbol, sp.Expr]]:
    """The angles themselves, for output only (after ``angle_definitions``)."""
    return [
        (phi, sp.atan2(sin_phi, cos_phi)),
        (alpha, sp.atan2(sin_alpha, cos_alpha)),
        (beta, sp.atan2(sin_beta, cos_beta)),
    ]


def to_trig_symbols(expr):
    """Replace sin/cos of the angle symbols by their algebraic symbols."""
    result = expr.xreplace(TRIG_SYMBOLS)
    leftover = [f for f in sp.preorder_traversal(result) if isinstance(f, (sp.sin, sp.cos))]
    if leftover:
        raise ValueError(f"trigonometric terms left after substitution: {leftover[:3]}")
    return result


def constraint_residuals() -> sp.Matrix:
    """Loop-closure of A -> C8 -> D, horizontal (in-plane) and vertical parts.

    They vanish identically for the closed forms above; the kinematics module
    differentiates them implicitly to obtain the angle rates.
    """
    rho = sp.sqrt((x - x_A) ** 2 + (y_D - y_A) ** 2)
    return sp.Matrix(
        [
            L1 * (sp.sin(beta) - sp.sin(alpha)) - rho,
            L1 * (sp.cos(beta) - sp.cos(alpha)) - (z_D - z),
        ]
    )


def plane_unit() -> sp.Matrix:
    """Horizontal in-plane unit vector u = (cos phi, sin phi, 0)."""
    return sp.Matrix([sp.cos(phi), sp.sin(phi), 0])


def plane_normal() -> sp.Matrix:
    """Normal of the leg plane n = k x u: a bar's angle delta turns about n."""
    return sp.Matrix([-sp.sin(phi), sp.cos(phi), 0])


def in_plane(delta: sp.Expr) -> sp.Matrix:
    """e(delta) = sin(delta) u + cos(delta) k: in-plane unit vector at delta from +z."""
    return sp.sin(delta) * plane_unit() + sp.cos(delta) * k_hat


def joint_points(e_alpha: sp.Matrix | None = None, e_beta: sp.Matrix | None = None) -> dict[str, sp.Matrix]:
    """Hinges and joints of the pantograph (docs/model.md, "Mechanism").

    ``e_alpha`` and ``e_beta`` are the bars' unit vectors: by default
    e(alpha) and e(beta) written out, or any vectors of symbols standing for them.
    """
    e_alpha = in_plane(alpha) if e_alpha is None else e_alpha
    e_beta = in_plane(beta) if e_beta is None else e_beta
    A = sp.Matrix([x_A, y_A, z])
    C8 = A + L1 * e_beta
    C7 = A + (L1 + L2) * e_beta
    D = sp.Matrix([x, y_D, z_D])  # equals C8 - L1 e(alpha) on the constraint
    C6 = D + L2 * e_beta
    C5 = C7 - (L1 + L2) * e_alpha  # foot
    return {"A": A, "D": D, "C5": C5, "C6": C6, "C7": C7, "C8": C8}


@dataclass(frozen=True)
class MassElement:
    """One of the ten mass elements of a leg."""

    name: str
    mass: sp.Symbol
    centroid: sp.Matrix
    # Slender bars only: the bar angle (alpha or beta), its unit axis and length.
    angle: sp.Symbol | None = None
    axis: sp.Matrix | None = None
    length: sp.Expr | None = None

    @property
    def is_bar(self) -> bool:
        return self.angle is not None

    @property
    def transverse_inertia(self) -> sp.Expr:
        """Slender homogeneous rod about its midpoint: J = m L^2 / 12."""
        return self.mass * self.length**2 / 12


def mass_elements(e_alpha: sp.Matrix | None = None, e_beta: sp.Matrix | None = None) -> list[MassElement]:
    """The ten mass elements of one leg, in the order m1 .. m10.

    This is the one place that assigns bars to links.  Under it the paper's
    bar masses are proportional to bar length (bars of equal density).
    """
    p = joint_points(e_alpha, e_beta)
    axes = {alpha: in_plane(alpha) if e_alpha is None else e_alpha, beta: in_plane(beta) if e_beta is None else e_beta}
    m1, m2, m3, m4, m5, m6, m7, m8, m9, m10 = LEG_MASSES

    def bar(name, mass, start, end, angle, length):
        return MassElement(name, mass, (p[start] + p[end]) / 2, angle, axes[angle], length)

    return [
        bar("bar1_C7_C5", m1, "C7", "C5", alpha, L1 + L2),
        bar("bar2_A_C7", m2, "A", "C7", beta, L1 + L2),
        bar("bar3_C8_D", m3, "C8", "D", alpha, L1),
        bar("bar4_D_C6", m4, "D", "C6", beta, L2),
        MassElement("foot_C5", m5, p["C5"]),
        MassElement("joint_C6", m6, p["C6"]),
        MassElement("joint_C7", m7, p["C7"]),
        MassElement("joint_C8", m8, p["C8"]),
        MassElement("slider_xy_C9", m9, p["D"] + d9 * j_hat),
        MassElement("slider_z_C10", m10, p["A"] + d10 * j_hat),
    ]
