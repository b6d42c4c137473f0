r"""Exact (sympy) derivations of the velocity terms from each paper's own inertia matrix.

No Pinocchio here: the papers' printed inertia matrices (:mod:`mmdyn.papers`, which the
numeric validation shows equal to Pinocchio's) are evaluated with symbols, the velocity
terms are derived from them (Christoffel for the diff paper's true coordinates;
Euler–Poincaré on SE(2) for the omni paper's body-frame quasi-velocities, see
:mod:`.reference`), and compared with the printed C term by term.  The result is, for
every term that differs, the exact expression ``printed - derived``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

__all__ = ["diff_term_differences", "omni_term_differences"]


def _sympy() -> Any:
    from ..optional import require

    return require("sympy", feature="the exact symbolic derivations (mmdyn validate)", extra="validate")


def _terms(expr_rows: Sequence[Any], velocities: Sequence[Any]) -> dict[tuple[int, tuple[int, ...]], Any]:
    sp = _sympy()

    out = {}
    for k, expr in enumerate(expr_rows):
        poly = sp.Poly(sp.expand(expr), *velocities)
        for mono, coeff in poly.terms():
            out[(k, mono)] = coeff
    return out


def _label(mono: Sequence[int], names: Sequence[str]) -> str:
    parts = []
    for name, power in zip(names, mono):
        parts += [name] * power
    return f"{parts[0]}^2" if len(parts) == 2 and parts[0] == parts[1] else "*".join(parts)


def _differences(
    printed_rows: Sequence[Any], derived_rows: Sequence[Any], velocities: Sequence[Any], names: Sequence[str]
) -> dict:
    sp = _sympy()

    a, b = _terms(printed_rows, velocities), _terms(derived_rows, velocities)
    out = {}
    for key in sorted(set(a) | set(b)):
        diff = sp.simplify(sp.trigsimp(a.get(key, 0) - b.get(key, 0)))
        if diff != 0:
            k, mono = key
            out[(k + 1, _label(mono, names))] = {
                "printed": str(sp.simplify(a.get(key, 0))),
                "derived": str(sp.simplify(b.get(key, 0))),
                "printed_minus_derived": str(diff),
            }
    return out


@functools.lru_cache(maxsize=1)
def omni_term_differences() -> dict:
    """``{(row, "a*b"): {"printed", "derived", "printed_minus_derived"}}`` for the omni C.

    Rows are 1-based (1-3: x_m, y_m, φ_m body-frame base equations; 4-6: q1, q2, q3);
    velocity names ``vx, vy, w`` (body twist) and ``dq1, dq2, dq3``.  Takes a few seconds.
    """
    sp = _sympy()

    from ..papers.omni import model as P

    m = sp.symbols("m0:6", positive=True)
    inert = [(0,) * 6] + [tuple(sp.symbols(f"I{i}xx I{i}yy I{i}zz I{i}xy I{i}xz I{i}yz")) for i in range(1, 6)]
    pcx = (0, *sp.symbols("pc1x pc2x pc3x pc4x pc5x"))
    pcz = (0, *sp.symbols("pc1z pc2z pc3z pc4z pc5z"))
    l1, l2, l4, lmx, I0zz, g = sp.symbols("l1 l2 l4 l_mx I0zz g")
    p = P.OmniParams(
        m=m, I0zz=I0zz, inertia=tuple(inert), l1=l1, l2=l2, l4=l4, lmx=lmx, pcx=pcx, pcz=pcz,
        L_bar=1, r_bar=1, J_bar=0, directions=((1, 0), (0, 1), (1, 1)), g=g,
    )  # fmt: skip
    q = sp.symbols("x y phi q1 q2 q3")
    names = ["vx", "vy", "w", "dq1", "dq2", "dq3"]
    eta = sp.symbols(" ".join(names))
    e = sp.Matrix(eta)
    Mp = sp.Matrix(P.M(p, q, xp=sp))
    printed = sp.Matrix(P.C(p, q, eta, xp=sp)) * e
    dM = {j: Mp.diff(q[j]) for j in (3, 4, 5)}
    derived = sum((dM[j] * eta[j] for j in dM), sp.zeros(6, 6)) * e
    mom = Mp * e
    vx, vy, w = eta[:3]
    derived[0] += -w * mom[1]
    derived[1] += w * mom[0]
    derived[2] += -vy * mom[0] + vx * mom[1]
    for j in dM:
        derived[j] += -sp.Rational(1, 2) * (e.T * dM[j] * e)[0]
    return _differences(list(printed), list(derived), eta, names)


@functools.lru_cache(maxsize=1)
def diff_term_differences() -> dict:
    """Same for the diff paper: Christoffel terms of its printed D (A.1) against (A.2)."""
    sp = _sympy()

    from ..papers.diff import model as P

    syms = sp.symbols("m1 m2 m3 I1zz I2xx I2yy I2zz I3xx I3yy I3zz p_x p_y L_x L_y L1 L2 Lc1 Lc2 R L h g")
    p = P.DiffParams(*syms)
    q = sp.symbols("x y theta phi1 phi2")
    names = ["dx", "dy", "dtheta", "dphi1", "dphi2"]
    qd = sp.symbols(" ".join(names))
    e = sp.Matrix(qd)
    Dp = sp.Matrix(P.D(p, q, xp=sp))
    printed = sp.Matrix(P.C(p, q, qd, xp=sp)) * e
    dD = [Dp.diff(qi) for qi in q]
    Ddot = sum((dD[i] * qd[i] for i in range(5)), sp.zeros(5, 5))
    derived = Ddot * e - sp.Matrix([sp.Rational(1, 2) * (e.T * dD[k] * e)[0] for k in range(5)])
    return _differences(list(printed), list(derived), qd, names)
