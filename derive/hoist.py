"""Split bilinear forms into robot-only weights and time-varying monomials.

An output  sum_k w_k(robot) * monomial_k(t)  is emitted as two kernels: one
evaluates the weights w_k once per robot and leg, the other the monomials at
every time point.  Weights that repeat (up to sign) are stored once.
"""

from __future__ import annotations

import sympy as sp


def split_weights(terms: dict[str, sp.Expr], time_varying, weight_prefix: str = "w"):
    """Return (weights, outputs): weight symbol -> robot-only expression, and the
    outputs rewritten as sums of weight * monomial."""
    time_varying = tuple(time_varying)
    weights: dict[sp.Symbol, sp.Expr] = {}
    lookup: dict[sp.Expr, sp.Expr] = {}  # weight expression -> +-symbol
    outputs = {}
    for name, expr in terms.items():
        by_monomial: dict[sp.Expr, sp.Expr] = {}
        for term in sp.Add.make_args(sp.expand(expr)):
            weight, monomial = term.as_independent(*time_varying, as_Add=False)
            by_monomial[monomial] = by_monomial.get(monomial, sp.S.Zero) + weight
        total = sp.S.Zero
        for monomial in sorted(by_monomial, key=sp.default_sort_key):
            weight = sp.factor_terms(sp.expand(by_monomial[monomial]))
            if weight == 0:
                continue
            if weight.is_Number:
                total += weight * monomial
                continue
            if weight not in lookup:
                if -weight in lookup:
                    lookup[weight] = -lookup[-weight]
                else:
                    symbol = sp.Symbol(f"{weight_prefix}{len(weights)}", real=True)
                    weights[symbol] = weight
                    lookup[weight] = symbol
            total += lookup[weight] * monomial
        outputs[name] = total
    return weights, outputs
