r"""Entry-by-entry comparison of the papers' printed models with mmdyn's Pinocchio model.

For each robot, over ``n_params`` random physically valid parameter sets
(:mod:`.sampling`) × ``n_states`` random states (seeded), every entry of every printed
quantity is evaluated next to mmdyn's value **in the same coordinates**:

* diff — the paper's world coordinates q = [x, y, θ, φ1, φ2]: mmdyn's body-frame tree is
  converted with :mod:`mmdyn.conventions` (M_w = Tᵀ M T, h_w = Tᵀ(M Ṫ q̇ + h)).  The wheels
  are massless, as in the paper, so the wheel coordinates drop out.
* omni — the appendix's body-frame quasi-velocities η_m (base_velocity="body"), the
  acceleration being the time derivative of the body components (eq. 25).  The appendix
  M excludes the wheels, which enter as H: mmdyn's D̄ - H is compared with M, and
  D̄(J̄) - D̄(0) with H.

C is not unique, so the comparison is on the vector C(q, q̇) q̇, row by row, and on its
unique quadratic-form coefficients ("terms", :func:`.reference.quadratic_terms`).  Every
term is also derived independently of Pinocchio from the paper's own inertia matrix
(:mod:`.reference`), which decides, for a mismatch, which side is right.

Verdicts: an entry *matches* when ``max |paper - mmdyn| <= RTOL · max(scale, FLOOR · Q)``
with RTOL = 1e-9, ``scale`` the entry's largest magnitude over the samples and ``Q`` the
largest entry of that quantity (FLOOR = 1e-3): structural zeros are judged against the
quantity's size, since their rounding noise scales with the terms that cancel in them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..conventions import rotate, rotate_back, world_bias, world_mass_matrix

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = [
    "RTOL",
    "RTOL_FD",
    "FLOOR",
    "Entry",
    "Accumulator",
    "validate_diff",
    "validate_omni",
    "mismatches",
    "summarize",
    "term_name",
]

RTOL = 1e-9  #: rounding-level agreement (closed forms vs Pinocchio)
RTOL_FD = 1e-5  #: agreement with the finite-difference references of :mod:`.reference`
FLOOR = 1e-3  #: an entry's scale is at least FLOOR × the largest entry of its quantity


@dataclass
class Entry:
    """One compared item: its worst absolute and relative error and its verdict."""

    quantity: str
    index: tuple
    label: str
    max_abs: float = 0.0
    scale: float = 0.0
    samples: int = 0
    # independent reference (no Pinocchio): its worst error against mmdyn and the paper
    ref_vs_mmdyn: float | None = None
    ref_vs_paper: float | None = None
    verdict: str = ""
    max_rel: float = 0.0

    def as_dict(self) -> dict:
        """The entry as plain JSON-able values (for validation.json)."""
        return {k: getattr(self, k) for k in (
            "quantity", "label", "max_abs", "max_rel", "scale", "samples", "verdict",
            "ref_vs_mmdyn", "ref_vs_paper")} | {"index": list(self.index)}  # fmt: skip


@dataclass
class Accumulator:
    """Collects per-entry errors over samples, then assigns verdicts."""

    entries: dict = field(default_factory=dict)

    def add(self, quantity: str, paper: np.ndarray, mine: np.ndarray, labels: Callable[[tuple], str],
            ref: np.ndarray | None = None) -> None:  # fmt: skip
        """Fold one sample of ``quantity`` (the paper's value, mmdyn's, optionally a reference) into its entries."""
        paper, mine = np.asarray(paper, float), np.asarray(mine, float)
        for idx in np.ndindex(mine.shape):
            key = (quantity, idx)
            e = self.entries.get(key)
            if e is None:
                e = self.entries[key] = Entry(quantity, idx, labels(idx))
            e.max_abs = max(e.max_abs, abs(paper[idx] - mine[idx]))
            e.scale = max(e.scale, abs(mine[idx]), abs(paper[idx]))
            e.samples += 1
            if ref is not None:
                r = np.asarray(ref, float)[idx]
                e.ref_vs_mmdyn = max(e.ref_vs_mmdyn or 0.0, abs(r - mine[idx]))
                e.ref_vs_paper = max(e.ref_vs_paper or 0.0, abs(r - paper[idx]))

    def finish(self) -> list[Entry]:
        """The entries with their relative errors and verdicts ("match" / "mismatch")."""
        out = list(self.entries.values())
        qscale: dict[str, float] = {}
        for e in out:
            qscale[e.quantity] = max(qscale.get(e.quantity, 0.0), e.scale)
        for e in out:
            denom = max(e.scale, FLOOR * qscale[e.quantity], 1e-300)
            e.max_rel = e.max_abs / denom
            e.verdict = "match" if e.max_rel <= RTOL else "mismatch"
            if e.ref_vs_mmdyn is not None:
                e.ref_vs_mmdyn /= denom
                e.ref_vs_paper /= denom
        return out


def _labels_matrix(names: list[str]) -> Callable[[tuple], str]:
    return lambda idx: f"{names[idx[0]]},{names[idx[1]]}"


def _labels_vector(names: list[str]) -> Callable[[tuple], str]:
    return lambda idx: names[idx[0]]


def _term_view(Q: np.ndarray) -> np.ndarray:
    """(rows, n, n) coefficient array -> (rows, n(n+1)/2) over i <= j."""
    n = Q.shape[1]
    iu = np.triu_indices(n)
    return Q[:, iu[0], iu[1]]


def _term_labels(rows: list[str], vel: list[str]) -> Callable[[tuple], str]:
    n = len(vel)
    pairs = [(i, j) for i, j in zip(*np.triu_indices(n))]

    def label(idx: tuple) -> str:
        i, j = pairs[idx[1]]
        t = f"{vel[i]}^2" if i == j else f"{vel[i]}*{vel[j]}"
        return f"row {idx[0] + 1} ({rows[idx[0]]}): {t}"

    return label


def term_name(label: str) -> tuple[int, str]:
    """``"row 2 (y_m): w*dq1"`` -> ``(2, "w*dq1")``."""
    head, term = label.split(": ")
    return int(head.split()[1]), term


def _parameter_sets(
    sampler: Callable[[np.random.Generator], dict], rng: np.random.Generator, n: int, include_table: bool
) -> list:
    """``n`` parameter override sets: the tables' values (None) first if asked, then random."""
    n = max(n, 1)
    return ([None] if include_table else []) + [sampler(rng) for _ in range(n - int(include_table))]


def _states(robot: MobileManipulator, rng: np.random.Generator, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    return [robot.random_state(rng) for _ in range(n)]


# --------------------------------------------------------------------------- diff
def validate_diff(
    n_params: int = 100,
    n_states: int = 10,
    seed: int = 0,
    include_table: bool = True,
    progress: Callable[..., Iterable[Any]] | None = None,
) -> dict:
    """Compare the diff paper's (A.1)-(A.3), (9), (10), (11) with mmdyn; see the module doc."""
    import mmdyn

    from ..papers.diff import model as P
    from .reference import christoffel, mdot_skew_violation, quadratic_terms
    from .sampling import random_diff_params

    rng = np.random.default_rng(seed)
    acc = Accumulator()
    qn = ["x", "y", "theta", "phi1", "phi2"]
    vn = ["dx", "dy", "dtheta", "dphi1", "dphi2"]
    en = ["v", "omega", "dphi1", "dphi2"]
    skew, fd_err, fd_scale = 0.0, 0.0, 0.0
    sets = _parameter_sets(random_diff_params, rng, n_params, include_table)
    for params in progress(sets, desc="diff") if progress else sets:
        robot = mmdyn.load("diff", params=params)
        p = P.DiffParams.from_params(robot.description.params)
        m = robot.model
        rows = [0, 1, 2] + [m.idx_vs[m.getJointId(n)] for n in ("phi1_joint", "phi2_joint")]
        for q, eta in _states(robot, rng, n_states):
            qm = robot.coordinates(q)
            th = qm[2]

            def tree_v(qd_w: np.ndarray, th: float = th, rows: list = rows, m: Any = m) -> np.ndarray:
                v = np.zeros(m.nv)
                v[0], v[1] = rotate_back(th, qd_w[0], qd_w[1])
                v[2:3] = qd_w[2]
                v[rows[3:]] = qd_w[3:]
                return v

            def full_qd(qd_w: np.ndarray, rows: list = rows, m: Any = m) -> np.ndarray:
                out = np.zeros(m.nv)
                out[rows] = qd_w
                return out

            def mine_bias(
                qd_w: np.ndarray, q: np.ndarray = q, th: float = th, rows: list = rows, robot: MobileManipulator = robot
            ) -> np.ndarray:
                t = robot.full(q, tree_v(qd_w))
                return (world_bias(t.M, t.nle, th, full_qd(qd_w)) - world_bias(t.M, t.G, th, 0 * full_qd(qd_w)))[rows]

            qd = rng.standard_normal(5)
            t = robot.full(q, tree_v(qd))
            Mw = world_mass_matrix(t.M, th)[np.ix_(rows, rows)]
            Dfun = lambda x, p=p: P.D(p, x)  # noqa: E731
            acc.add("D (A.1)", P.D(p, qm), Mw, _labels_matrix(qn))
            acc.add("G (A.3)", P.G(p, qm), world_bias(t.M, t.G, th, 0 * full_qd(qd))[rows], _labels_vector(qn))
            acc.add("C q̇ (A.2)", P.C(p, qm, qd) @ qd, mine_bias(qd), _labels_vector(qn), ref=christoffel(Dfun, qm, qd))
            Qp = quadratic_terms(lambda e, qm=qm, p=p: P.C(p, qm, e) @ e, 5)
            Qm = quadratic_terms(mine_bias, 5)
            Qr = quadratic_terms(lambda e, qm=qm, Dfun=Dfun: christoffel(Dfun, qm, e), 5)
            acc.add("C q̇ terms (A.2)", _term_view(Qp), _term_view(Qm), _term_labels(qn, vn), ref=_term_view(Qr))
            skew = max(skew, mdot_skew_violation(Dfun, lambda x, y, p=p: P.C(p, x, y), qm, qd))
            # kinematics and input map, world coordinates: S (9) and P = Sᵀ B (10)
            S_b = robot.S(q)[rows]
            S_w = S_b.copy()
            S_w[0], S_w[1] = rotate(th, S_b[0], S_b[1])
            acc.add("S (9)", P.S(qm), S_w, lambda idx: f"{qn[idx[0]]},{en[idx[1]]}")
            red_p = P.reduced(p, qm, eta)
            red_m = robot.reduced(q, eta)
            acc.add(
                "P = Sᵀ B (9)-(10)",
                red_p.P,
                red_m.P,
                lambda idx, robot=robot: f"{en[idx[0]]},{robot.actuator_names[idx[1]]}",
            )
            acc.add("D̄ (11)", red_p.D, red_m.D, _labels_matrix(en))
            acc.add("C̄ η (11)", red_p.Ceta, red_m.Ceta, _labels_vector(en))
            acc.add("Ḡ (11)", red_p.G, red_m.G, _labels_vector(en))
            tau = rng.standard_normal(4)
            a_p = np.linalg.solve(red_p.D, red_p.P @ tau - red_p.h)
            a_m = robot.eta_dot(q, eta, tau)
            fd_err, fd_scale = max(fd_err, np.abs(a_p - a_m).max()), max(fd_scale, np.abs(a_m).max())
    return {
        "robot": "diff",
        "samples": len(sets) * n_states,
        "parameter_sets": len(sets),
        "entries": acc.finish(),
        "paper_C_skew_violation": skew,
        "forward_dynamics": {"model": "(11) with (9), (10)", "max_abs_diff": fd_err, "max_abs_eta_dot": fd_scale},
    }


# --------------------------------------------------------------------------- omni
def validate_omni(
    n_params: int = 100,
    n_states: int = 10,
    seed: int = 0,
    include_table: bool = True,
    progress: Callable[..., Iterable[Any]] | None = None,
) -> dict:
    """Compare the omni paper's appendix M, C, G, Ā, H and (26) with mmdyn; see the module doc."""
    import mmdyn

    from ..papers.omni import model as P
    from .reference import euler_poincare_se2, mdot_skew_violation, quadratic_terms
    from .sampling import random_omni_params

    rng = np.random.default_rng(seed)
    acc = Accumulator()
    qn = ["x_m", "y_m", "phi_m", "q1", "q2", "q3"]
    vn = ["vx", "vy", "w", "dq1", "dq2", "dq3"]
    skew = 0.0
    fd = {"printed": [0.0, 0.0], "printed, C from Euler–Poincaré": [0.0, 0.0]}
    alt_mismatch: set = set()
    sets = _parameter_sets(random_omni_params, rng, n_params, include_table)
    for params in progress(sets, desc="omni") if progress else sets:
        body = mmdyn.load("omni", params=params, base_velocity="body")
        world = mmdyn.load("omni", params=params)
        zero_J = dict(params or {})
        zero_J["wheels"] = {**zero_J.get("wheels", {}), "spin_inertia": 0.0}
        body0 = mmdyn.load("omni", params=zero_J, base_velocity="body")
        p = P.OmniParams.from_params(body.description.params)
        Mfun = lambda x, p=p: P.M(p, x)  # noqa: E731
        acc.add("Ā (20)", P.A_bar(p), body.base_map.A_bar, lambda idx: f"{idx[0] + 1},{idx[1] + 1}")
        for q, eta in _states(body, rng, n_states):
            qm = body.coordinates(q)
            red = body.reduced(q, eta)
            Hm = P.H(p)
            acc.add("H", Hm, (red.D - body0.reduced(q, eta).D)[:3, :3], lambda idx: f"{idx[0] + 1},{idx[1] + 1}")
            Dm = red.D.copy()
            Dm[:3, :3] -= Hm
            acc.add("M (23)", P.M(p, qm), Dm, _labels_matrix(qn))
            acc.add("G (23)", P.G(p, qm), red.G, _labels_vector(qn))

            def mine(e: np.ndarray, q: np.ndarray = q, body: MobileManipulator = body) -> np.ndarray:
                return body.reduced(q, e, coriolis_matrix=False).Ceta

            acc.add("C q̇ (23)", P.C(p, qm, eta) @ eta, mine(eta), _labels_vector(qn),
                    ref=euler_poincare_se2(Mfun, qm, eta))  # fmt: skip
            Qp = quadratic_terms(lambda e, qm=qm, p=p: P.C(p, qm, e) @ e, 6)
            Qm = quadratic_terms(mine, 6)
            Qr = quadratic_terms(lambda e, qm=qm, Mfun=Mfun: euler_poincare_se2(Mfun, qm, e), 6)
            acc.add("C q̇ terms (23)", _term_view(Qp), _term_view(Qm), _term_labels(qn, vn), ref=_term_view(Qr))
            # the alternative reading of the base acceleration: body components of the world
            # acceleration, a_b = η̇_m + ω × v; then the velocity terms lose M[:, :2] (ω × v)
            Dfull = red.D

            def alt(e: np.ndarray, q: np.ndarray = q, Dfull: np.ndarray = Dfull) -> np.ndarray:
                wxv = np.array([-e[2] * e[1], e[2] * e[0], 0, 0, 0, 0])
                return mine(e, q) - Dfull @ wxv

            Qa = _term_view(quadratic_terms(alt, 6))
            bad = np.abs(_term_view(Qp) - Qa) > RTOL * np.maximum(np.abs(Qa), 1e-9 * np.abs(Qa).max())
            alt_mismatch |= {tuple(i) for i in np.argwhere(bad)}
            # skew: Ṁ along the true rates (ẋ, ẏ, φ̇ from η_m; M does not depend on x, y, φ)
            skew = max(skew, mdot_skew_violation(Mfun, lambda x, y, p=p: P.C(p, x, y), qm, eta))
            # whole model: (26) against mmdyn's world-frame reduced model
            q_w, eta_w = world.random_state(rng)
            tau = rng.standard_normal(6)
            a_m = world.eta_dot(q_w, eta_w, tau)
            a_p = P.PaperOmniModel(world, p).eta_dot(q_w, eta_w, tau)
            fd["printed"] = [max(fd["printed"][0], np.abs(a_p - a_m).max()), max(fd["printed"][1], np.abs(a_m).max())]
            a_c = _eta_dot_26_corrected(world, p, q_w, eta_w, tau)
            k = "printed, C from Euler–Poincaré"
            fd[k] = [max(fd[k][0], np.abs(a_c - a_m).max()), fd["printed"][1]]
    return {
        "robot": "omni",
        "samples": len(sets) * n_states,
        "parameter_sets": len(sets),
        "entries": acc.finish(),
        "paper_C_skew_violation": skew,
        "alternative_convention_mismatching_terms": len(alt_mismatch),
        "forward_dynamics": {f"(26), {k}": {"max_abs_diff": v[0], "max_abs_eta_dot": v[1]} for k, v in fd.items()},
    }


def _eta_dot_26_corrected(
    world: MobileManipulator, p: Any, q: np.ndarray, eta_w: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """(26) with the paper's M, G, H, Ā but C q̇ replaced by the Euler–Poincaré terms of M."""
    from ..papers.omni import model as P
    from .reference import euler_poincare_se2

    qm = world.coordinates(q)
    c, s = np.cos(qm[2]), np.sin(qm[2])
    RT = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
    eta_m = np.concatenate([RT @ eta_w[:3], eta_w[3:]])
    Mq = P.M(p, qm)
    Mq[:3, :3] += P.H(p)
    Ceta = euler_poincare_se2(lambda x: P.M(p, x), qm, eta_m)  # H is constant: no terms
    rhs = P.input_map(p) @ tau - Ceta - P.G(p, qm)
    # body equations Mq η̇_m = rhs, with η̇_m = Rᵀ η̈_w + Ṙᵀ η̇_w  (25)
    RTdot = eta_w[2] * np.array([[-s, c, 0], [-c, -s, 0], [0, 0, 0.0]])
    acc_m = np.linalg.solve(Mq, rhs)
    out = acc_m.copy()
    out[:3] = RT.T @ (acc_m[:3] - RTdot @ eta_w[:3])
    return out


def mismatches(result: dict) -> list[Entry]:
    """The entries of a ``validate_*`` result whose verdict is mismatch."""
    return [e for e in result["entries"] if e.verdict == "mismatch"]


def summarize(entries: Iterable[Entry]) -> dict[str, dict[str, int]]:
    """``{quantity: {"match": n, "mismatch": n}}``."""
    out: dict[str, dict[str, int]] = {}
    for e in entries:
        d = out.setdefault(e.quantity, {"match": 0, "mismatch": 0})
        d[e.verdict] += 1
    return out
