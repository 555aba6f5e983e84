"""Leg kinematics relative to the body, by the chain rule on intermediate symbols.

The angles phi, alpha, beta are symbols.  Their rates are linear in the slider
rates, with coefficients (the "angle partials") found by differentiating the
loop-closure constraint implicitly.  Time derivatives of any expression are
taken by the chain rule over the ``TIME_DERIVATIVE`` table, so no expression
is ever expanded in terms of x and z alone.
"""

from __future__ import annotations

import sympy as sp

from .geometry import (
    ANGLES,
    alpha,
    beta,
    constraint_residuals,
    k_hat,
    mass_elements,
    phi,
    plane_normal,
    x,
    x_A,
    xd,
    xdd,
    y_A,
    y_D,
    z,
    zd,
    zdd,
)

# Angle partials: d(angle)/dx and d(angle)/dz along the constraint.
phi_x, alpha_x, alpha_z, beta_x, beta_z = sp.symbols("phi_x alpha_x alpha_z beta_x beta_z", real=True)
ANGLE_PARTIALS = (phi_x, alpha_x, alpha_z, beta_x, beta_z)

# Angle rates and accelerations.
phid, alphad, betad = sp.symbols("phid alphad betad", real=True)
phidd, alphadd, betadd = sp.symbols("phidd alphadd betadd", real=True)
ANGLE_RATES = (phid, alphad, betad)
ANGLE_ACCELERATIONS = (phidd, alphadd, betadd)

# Coordinates, rates and accelerations in one fixed order.
COORDINATES = (x, z, phi, alpha, beta)
RATES = (xd, zd, phid, alphad, betad)
ACCELERATIONS = (xdd, zdd, phidd, alphadd, betadd)

# d/dt of each time-varying symbol.  The angle partials depend on (x, phi,
# alpha, beta) only; their rates are expanded on demand in ``time_derivative``.
TIME_DERIVATIVE: dict[sp.Symbol, sp.Expr] = {
    **dict(zip(COORDINATES, RATES)),
    **dict(zip(RATES, ACCELERATIONS)),
}


def angle_partial_definitions() -> list[tuple[sp.Symbol, sp.Expr]]:
    """Solve the differentiated constraints for the angle partials.

    phi = atan2(y_D - y_A, x - x_A) depends on x only.  The loop closure
    c(x, z, alpha, beta) = 0 gives  J [alpha_q, beta_q] = -dc/dq  for q in (x, z).
    """
    phi_of_x = sp.atan2(y_D - y_A, x - x_A)
    dphi_dx = sp.together(sp.diff(phi_of_x, x))

    c = constraint_residuals()
    jac = c.jacobian([alpha, beta])
    det = sp.factor(jac.det())  # L1**2 sin(alpha - beta), with the sine expanded
    adj = jac.adjugate()
    # On the constraint, d rho/dx = (x - x_A)/rho = cos(phi): keeps the partials short.
    rho = sp.sqrt((x - x_A) ** 2 + (y_D - y_A) ** 2)
    dc_dx = sp.diff(c, x).subs(rho, (x - x_A) / sp.cos(phi))
    dc_dz = sp.diff(c, z)
    sol_x = -(adj * dc_dx) / det
    sol_z = -(adj * dc_dz) / det
    return [
        (phi_x, dphi_dx),
        (alpha_x, sp.factor(sol_x[0])),
        (alpha_z, sp.factor(sol_z[0])),
        (beta_x, sp.factor(sol_x[1])),
        (beta_z, sp.factor(sol_z[1])),
    ]


def time_derivative(expr, partial_definitions: dict[sp.Symbol, sp.Expr]):
    """d(expr)/dt by the chain rule over TIME_DERIVATIVE (and the angle partials).

    Works element-wise on matrices.
    """
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(lambda e: time_derivative(e, partial_definitions))
    result = sp.S.Zero
    for symbol, rate in TIME_DERIVATIVE.items():
        result += sp.diff(expr, symbol) * rate
    for symbol in ANGLE_PARTIALS:
        if expr.has(symbol):
            result += sp.diff(expr, symbol) * time_derivative(partial_definitions[symbol], {})
    return result


def angle_rate_definitions(partial_definitions) -> list[tuple[sp.Symbol, sp.Expr]]:
    """Angle rates (linear in slider rates) and their time derivatives."""
    rates = list(rate_substitution().items())
    accelerations = [
        (acceleration, time_derivative(rate_expr, partial_definitions))
        for (_, rate_expr), acceleration in zip(rates, ANGLE_ACCELERATIONS)
    ]
    return rates + accelerations


def rate_substitution() -> dict[sp.Symbol, sp.Expr]:
    """Angle rates written out in slider rates: used to take virtual velocities."""
    return {
        phid: phi_x * xd,
        alphad: alpha_x * xd + alpha_z * zd,
        betad: beta_x * xd + beta_z * zd,
    }


def virtual_velocity(velocity, slider_rate: sp.Symbol):
    """Partial of a velocity (linear in the rates) with respect to one slider rate."""
    return velocity.xreplace(rate_substitution()).diff(slider_rate)


def element_kinematics(partial_definitions):
    """Position, velocity and acceleration relative to the body, per mass element."""
    rows = []
    for element in mass_elements():
        position = element.centroid
        velocity = time_derivative(position, partial_definitions)
        acceleration = time_derivative(velocity, partial_definitions)
        rows.append((element, position, velocity, acceleration))
    return rows


def bar_angular_velocity(element) -> sp.Matrix:
    """omega = phi' k + delta' n, n the leg-plane normal (paper eq 5.1)."""
    delta_rate = {alpha: alphad, beta: betad}[element.angle]
    return phid * k_hat + delta_rate * plane_normal()


__all__ = [
    "kinematics_terms",
    "ANGLES",
    "ANGLE_PARTIALS",
    "ANGLE_RATES",
    "ANGLE_ACCELERATIONS",
    "angle_partial_definitions",
    "angle_rate_definitions",
    "time_derivative",
    "virtual_velocity",
    "element_kinematics",
    "bar_angular_velocity",
]


def kinematics_terms(partial_definitions) -> dict[str, sp.Expr]:
    """Named outputs of the kinematics kernel: angles, element and bar motion.

    Positions are relative to C; velocities and accelerations are relative to
    the body (add v_C i, a_C i for the absolute values).
    """
    terms: dict[str, sp.Expr] = {}
    for name, symbol in zip(("phi", "alpha", "beta"), ANGLES):
        terms[name] = symbol
    for name, symbol in zip(("phid", "alphad", "betad"), ANGLE_RATES):
        terms[name] = symbol
    for name, symbol in zip(("phidd", "alphadd", "betadd"), ANGLE_ACCELERATIONS):
        terms[name] = symbol
    for element, position, velocity, acceleration in element_kinematics(partial_definitions):
        for label, vector in (("p", position), ("v", velocity), ("a", acceleration)):
            for axis, component in zip("xyz", vector):
                terms[f"{element.name}_{label}{axis}"] = component
    # Bars at the same angle turn together: bars 1 and 3 at alpha, 2 and 4 at beta.
    done = set()
    for element in mass_elements():
        if not element.is_bar or element.angle in done:
            continue
        done.add(element.angle)
        omega = bar_angular_velocity(element)
        epsilon = time_derivative(omega, partial_definitions)
        for label, vector in (("omega", omega), ("eps", epsilon)):
            for axis, component in zip("xyz", vector):
                terms[f"{label}_{element.angle}_{axis}"] = component
    return terms
