"""The whole-robot equations and Jourdain's principle at one point: the resultants of
body and legs about C, the normal forces of three support feet, each leg's motor forces
from its ground force (eq 27), and the stability margin."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.forces import P_FRICTION, P_LATERAL, P_NORMAL, P_THRUST_X, P_THRUST_Z, LegTerms
from quadsym.dynamics.jit import kernel, outlined_kernel
from quadsym.generated import leg_dynamics as dyn


def thrusts_kernel(with_lateral: bool):
    """The (F_D, F_A) kernel of eq 27, written once: Jourdain's principle for a leg
    with ground force (F, F_y, N) at point j.  Without lateral friction the F_y terms
    are left out when the kernel is built, not multiplied by zero at every point
    (a product with 0.0 is not folded away and cost the block loop 2 %)."""

    @kernel
    def thrusts(terms: np.ndarray, leg: int, j: int, f: float, f_y: float, n: float) -> tuple:
        thrust_x = -terms[leg, dyn.Q_X, j] - f * terms[leg, dyn.FOOT_VX_PER_XD, j]
        thrust_z = -terms[leg, dyn.Q_Z, j] - f * terms[leg, dyn.FOOT_VX_PER_ZD, j]
        if with_lateral:
            thrust_x = thrust_x - f_y * terms[leg, dyn.FOOT_VY_PER_XD, j]
            thrust_z = thrust_z - f_y * terms[leg, dyn.FOOT_VY_PER_ZD, j]
        thrust_x = thrust_x - n * terms[leg, dyn.FOOT_VZ_PER_XD, j]
        thrust_z = thrust_z - n * terms[leg, dyn.FOOT_VZ_PER_ZD, j]
        return thrust_x, thrust_z

    return thrusts


jourdain_thrusts = thrusts_kernel(with_lateral=True)
"""(F_D, F_A) of a leg with ground force (F, F_y, N) at point j (eq 27)."""
support_thrusts = thrusts_kernel(with_lateral=False)
"""(F_D, F_A) of a leg with ground force (F, 0, N): f_y is not read."""


@kernel
def store_leg_forces(terms, j: int, i, leg: int, n_value: float, f_value: float, fy_value: float, per_leg) -> float:
    """A leg's ground force (N, F, F_y) and its thrusts (eq 27) at point j into column i
    of ``per_leg``; returns their sum (for the point's checksum)."""
    thrust_x, thrust_z = jourdain_thrusts(terms, leg, j, f_value, fy_value, n_value)
    per_leg[P_NORMAL, leg, i] = n_value
    per_leg[P_FRICTION, leg, i] = f_value
    per_leg[P_LATERAL, leg, i] = fy_value
    per_leg[P_THRUST_X, leg, i] = thrust_x
    per_leg[P_THRUST_Z, leg, i] = thrust_z
    return n_value + f_value + fy_value + thrust_x + thrust_z


@kernel
def edge_distance_of(px, py, qx, qy, rx, ry, cx, cy) -> float:
    """Distance of (cx, cy) to the line PQ, positive on the side of R (scalars only)."""
    ex, ey = qx - px, qy - py
    side = ex * (cy - py) - ey * (cx - px)
    side = -side if ex * (ry - py) - ey * (rx - px) < 0.0 else side
    return side / math.sqrt(ex * ex + ey * ey)


@outlined_kernel
def edge_distance(px: float, py: float, qx: float, qy: float, rx: float, ry: float, cx: float, cy: float) -> float:
    """edge_distance_of out of line (the per-point path)."""
    return edge_distance_of(px, py, qx, qy, rx, ry, cx, cy)


@kernel
def leg_sum(terms, row: int, j: int, start: float) -> float:
    """start + terms[leg, row, j] over the four legs, in leg order (written out: an
    inner loop would keep LLVM from vectorizing the block loop around it)."""
    return ((start + terms[0, row, j]) + terms[1, row, j]) + terms[2, row, j] + terms[3, row, j]


@kernel
def body_constants(robot: LegTerms) -> tuple:
    """(body inertia and gravity force x, z, total mass, the force scale below which a
    foot counts as unloaded, body gravity force y): robot numbers the per-point code
    needs, taken out of ``robot`` once (reading an array-holding tuple inside a loop
    costs a reference count)."""
    body_mass, total_mass = robot.body_mass, robot.total_mass
    return -body_mass * robot.a_C, -body_mass * robot.g, total_mass, 1e-9 * total_mass * robot.g, body_mass * robot.g_y


@kernel
def robot_resultants(terms: np.ndarray, j: int, body: tuple) -> tuple:
    """Resultant force and moment about C of body and legs (inertia plus gravity)."""
    return (
        leg_sum(terms, dyn.FORCE_X, j, body[0]),
        leg_sum(terms, dyn.FORCE_Y, j, body[4]),
        leg_sum(terms, dyn.FORCE_Z, j, body[1]),
        leg_sum(terms, dyn.MOMENT_X, j, 0.0),
        leg_sum(terms, dyn.MOMENT_Y, j, 0.0),
        leg_sum(terms, dyn.MOMENT_Z, j, 0.0),
    )


@kernel
def larger_of(first: float, second: float) -> float:
    """max of two floats as a select (numba's max keeps LLVM from vectorizing a loop)."""
    return first if first > second else second


@kernel
def support_normals(feet: tuple, resultants: tuple, lateral: bool) -> tuple:
    """(N_a, N_b, N_c, collinear) of support feet at ``feet`` = (x_a, y_a, z_a, x_b, ...,
    z_c) from the resultants (force x, y, z, moment x, y, ...): sum F_z, sum M_x and sum M_y.

    All support feet stand on the ground plane, so sum z F = z_ground sum F and the
    normal forces decouple from the friction:
      sum N = -R_z,  sum y N = -M_x,  sum x N = M_y - z_ground R_x.
    """
    xa, ya, za, xb, yb, zb, xc, yc, zc = feet
    force_x, force_y, force_z, moment_x, moment_y = (
        resultants[0],
        resultants[1],
        resultants[2],
        resultants[3],
        resultants[4],
    )
    z_ground = (za + zb + zc) / 3.0
    total_n = -force_z
    # With lateral friction sum F_y = -R_y enters sum M_x through z F_y.
    moment_n_y = -moment_x - z_ground * force_y if lateral else -moment_x
    moment_n_x = moment_y - z_ground * force_x
    # Cramer's rule on [[1, 1, 1], [ya, yb, yc], [xa, xb, xc]].
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    span = larger_of(larger_of(abs(xa - xc), abs(xb - xc)), larger_of(abs(ya - yc), abs(yb - yc)))
    collinear = not abs(det) > 1e-9 * span * span
    det = 1.0 if collinear else det
    n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det
    n_b = (total_n * (yc * xa - ya * xc) - moment_n_y * (xa - xc) + moment_n_x * (ya - yc)) / det
    return n_a, n_b, total_n - n_a - n_b, collinear


@kernel
def normal_forces(terms: np.ndarray, j: int, legs: tuple, resultants: tuple, lateral: bool) -> tuple:
    """support_normals of the support legs (a, b, single) at point j."""
    return support_normals(support_feet(terms, j, legs), resultants, lateral)


@kernel
def support_feet(terms: np.ndarray, j: int, legs: tuple) -> tuple:
    """(x, y, z) of the feet of support legs (a, b, single) at point j, one after the other."""
    a, b, single = legs[0], legs[1], legs[2]
    return (
        terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j], terms[a, dyn.FOOT_Z, j],
        terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j], terms[b, dyn.FOOT_Z, j],
        terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j], terms[single, dyn.FOOT_Z, j],
    )  # fmt: skip


@kernel
def centre_of_mass(terms: np.ndarray, j: int, total_mass: float) -> tuple:
    """(x, y) of the whole robot's centre of mass at point j: the body's centroid is C,
    the origin, so only the legs' mass moments count; total_mass includes the body."""
    centre_x = 0.0
    centre_y = 0.0
    for leg in range(4):
        centre_x += terms[leg, dyn.MASS_MOMENT_X, j]
        centre_y += terms[leg, dyn.MASS_MOMENT_Y, j]
    return centre_x / total_mass, centre_y / total_mass


@kernel
def triangle_margin(terms: np.ndarray, j: int, legs: tuple, total_mass: float) -> float:
    """Signed distance of the robot's centre of mass (ground projection) to the nearest
    edge of the support triangle; > 0 inside."""
    a, b, single = legs
    xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
    xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
    xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
    centre_x, centre_y = centre_of_mass(terms, j, total_mass)
    return min(
        edge_distance(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
        edge_distance(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
        edge_distance(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
    )


@outlined_kernel
def four_feet_margin(terms, j, total_mass: float) -> float:
    """Signed distance of the centre of mass (ground projection) to the nearest edge of
    the support polygon of four feet, the convex hull's edges; > 0 inside."""
    centre_x, centre_y = centre_of_mass(terms, j, total_mass)
    margin = np.inf
    for p in range(4):
        for q in range(p + 1, 4):
            px, py = terms[p, dyn.FOOT_X, j], terms[p, dyn.FOOT_Y, j]
            qx, qy = terms[q, dyn.FOOT_X, j], terms[q, dyn.FOOT_Y, j]
            sides = 0.0
            other = -1
            hull_edge = True
            for r in range(4):
                if r == p or r == q:
                    continue
                side = (qx - px) * (terms[r, dyn.FOOT_Y, j] - py) - (qy - py) * (terms[r, dyn.FOOT_X, j] - px)
                if sides * side < 0.0:
                    hull_edge = False
                sides = side if sides == 0.0 else sides
                other = r
            if hull_edge and other >= 0:
                rx, ry = terms[other, dyn.FOOT_X, j], terms[other, dyn.FOOT_Y, j]
                margin = min(margin, edge_distance(px, py, qx, qy, rx, ry, centre_x, centre_y))
    return margin


@kernel
def support_roles(swing: int) -> tuple:
    """(a, b, single, swing) with leg ``swing`` in the air: the double-support pair a,
    b = a + 2 on the other side (B1, B3 on the right, B2, B4 on the left), the third
    support leg (the swing leg's partner on its side) and the swing leg."""
    a = 1 - swing % 2
    return a, a + 2, (swing + 2) % 4, swing
