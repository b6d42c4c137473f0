"""Run the validation and write its report: Markdown for people, JSON for programs."""

from __future__ import annotations

import datetime
import platform
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import io
from .compare import FLOOR, RTOL, RTOL_FD, mismatches, summarize, term_name, validate_diff, validate_omni
from .diagnoses import DIAGNOSES

__all__ = ["run_validation", "write_report", "ROBOTS"]

ROBOTS = ("diff", "omni")

_CONVENTIONS = {
    "diff": (
        "The appendix uses the paper's world coordinates q = [x, y, θ, φ1, φ2].  mmdyn's tree "
        "has a body-frame planar base; its M and C q̇ + G are converted to world-frame rates "
        "with mmdyn.conventions (M_w = Tᵀ M T, h_w = Tᵀ(M Ṫ q̇ + h)).  Wheels are massless in "
        "both.  The chassis CoM is placed at body (p_y, -p_x), the shoulder at (L_y, L_x), as "
        "the appendix and eq. (1) have them (urdf/README.md)."
    ),
    "omni": (
        "The appendix (eq. 23) uses the mobile's body-frame twist η_m (quasi-velocities) and, "
        "by (24)-(25), takes as its acceleration η̈_m = O_wRᵀ η̈_w + O_wṘᵀ η̇_w: the time "
        "derivative of the body-frame components.  That is the convention of mmdyn's "
        "body-frame reduced model (Pinocchio's planar joint), which is compared term by term "
        "(base_velocity='body').  The appendix M excludes the wheels, which enter as "
        "H = Ā R̄⁻¹ J̄ R̄⁻¹ Āᵀ: M is compared with D̄ - H and H with D̄(J̄) - D̄(0).  (26) is "
        "compared with mmdyn's world-frame model through the accelerations it predicts."
    ),
}


def run_validation(
    robots: Sequence[str] = ROBOTS,
    samples: int = 1000,
    seed: int = 0,
    *,
    symbolic: bool = True,
    engine: bool = True,
    progress: Callable[..., Iterable[Any]] | None = None,
) -> dict:
    """Validate ``robots``; ``samples`` (q, q̇) samples each, over samples // 10 parameter sets."""
    n_params, n_states = max(1, samples // 10), 10 if samples >= 10 else samples
    out = {
        "mmdyn_version": _version(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": f"{platform.python_implementation()} {platform.python_version()}, {platform.machine()}",
        "seed": seed,
        "tolerances": {
            "rtol": RTOL,
            "floor": FLOOR,
            "rtol_finite_differences": RTOL_FD,
            "rule": "match iff max|paper - mmdyn| <= rtol * max(entry scale, floor * largest entry of the quantity)",
        },  # fmt: skip
        "robots": {},
    }
    for name in robots:
        run = {"diff": validate_diff, "omni": validate_omni}[name]
        res = run(n_params=n_params, n_states=n_states, seed=seed, progress=progress)
        out["robots"][name] = _robot_section(name, res, symbolic=symbolic, engine=engine, seed=seed)
    undiagnosed = [(r, m["label"]) for r, sec in out["robots"].items() for m in sec["mismatches"] if not m["diagnosis"]]
    out["undiagnosed"] = undiagnosed
    out["verdict"] = (
        "every mismatch has a diagnosis" if not undiagnosed else f"{len(undiagnosed)} mismatch(es) without a diagnosis"
    )
    return out


def _robot_section(name: str, res: dict, *, symbolic: bool, engine: bool, seed: int) -> dict:
    entries = res["entries"]
    sym = {}
    if symbolic:
        from .symbolic import diff_term_differences, omni_term_differences

        sym = {"diff": diff_term_differences, "omni": omni_term_differences}[name]()
    rows_with_bad_terms = set()
    mism = []
    for e in mismatches(res):
        d = e.as_dict()
        diag = None
        if "terms" in e.quantity:
            row, term = term_name(e.label)
            rows_with_bad_terms.add(row)
            key = (name, "Cqd", row, term)
            if key in DIAGNOSES:
                dg = DIAGNOSES[key]
                diag = {"kind": dg.kind, "entries": dg.entries, "text": dg.text}
                if (row, term) in sym:
                    diag["symbolic"] = sym[(row, term)]
        elif e.quantity.startswith("C q̇ ("):
            row = e.index[0] + 1
            diag = {"kind": "follows from its terms", "entries": f"row {row}",
                    "text": f"row {row} of C q̇ contains mismatching terms (listed with their diagnoses)"}  # fmt: skip
        d["diagnosis"] = diag
        mism.append(d)
    # a row-level diagnosis only stands if that row really has mismatching terms
    for d in mism:
        if (
            d["diagnosis"]
            and d["diagnosis"]["kind"] == "follows from its terms"
            and d["index"][0] + 1 not in rows_with_bad_terms
        ):
            d["diagnosis"] = None
    worst_match = {}
    for e in entries:
        if e.verdict == "match":
            worst_match[e.quantity] = max(worst_match.get(e.quantity, 0.0), e.max_rel)
    ref_support = [
        {"label": e.label, "ref_vs_mmdyn": e.ref_vs_mmdyn, "ref_vs_paper": e.ref_vs_paper}
        for e in mismatches(res) if e.ref_vs_mmdyn is not None
    ]  # fmt: skip
    section = {
        "samples": res["samples"],
        "parameter_sets": res["parameter_sets"],
        "conventions": _CONVENTIONS[name],
        "summary": summarize(entries),
        "worst_relative_error_of_matches": worst_match,
        "paper_C_skew_violation": res["paper_C_skew_violation"],
        "paper_C_is_skew_consistent": bool(res["paper_C_skew_violation"] < 1e-6),
        "forward_dynamics": res["forward_dynamics"],
        "mismatches": mism,
        "independent_reference_on_mismatches": ref_support,
        "symbolic_differences": {f"row {r}: {t}": v for (r, t), v in sym.items()},
        "entries": [e.as_dict() for e in entries],
    }
    if "alternative_convention_mismatching_terms" in res:
        section["alternative_convention_mismatching_terms"] = res["alternative_convention_mismatching_terms"]
    if engine:
        section["engine"] = _engines(name, seed)
    return section


def _engines(name: str, seed: int) -> list[dict]:
    import mmdyn

    from ..exceptions import MmdynError
    from .engines import compare_with_mujoco
    from .sampling import random_params

    out = []
    rng = np.random.default_rng(seed + 1)
    cases = [("table values", None)] + [(f"random parameters #{i + 1}", random_params(name, rng)) for i in range(3)]
    for label, params in cases:
        try:
            res = compare_with_mujoco(mmdyn.load(name, params=params), seed=seed)
            res["case"] = label
        except MmdynError as exc:
            res = {"robot": name, "case": label, "refused": str(exc)}
        out.append(res)
    return out


def _fmt(x: float | None, spec: str = ".2e") -> str:
    return "—" if x is None else format(x, spec)


def _markdown(rep: dict) -> str:
    L = ["# mmdyn validation report: the papers' appendices against Pinocchio", ""]
    L += [
        f"mmdyn {rep['mmdyn_version']}, {rep['date']}, {rep['machine']}, seed {rep['seed']}.",
        "",
        "## How to read it",
        "",
        "Every entry of each paper's printed model (`mmdyn.papers`, transcribed as printed) is "
        "evaluated next to mmdyn's Pinocchio-based model in the same coordinates, over random "
        "physically valid parameter sets (CoM offsets, products of inertia and lengths the "
        "tables set to zero become non-zero) × random states.  An entry **matches** when "
        f"max |paper − mmdyn| ≤ {RTOL:g} × max(its scale, {FLOOR:g} × the quantity's largest "
        "entry).  C is not unique, so C·q̇ is compared row by row and through its unique "
        "quadratic-form coefficients (*terms*, one per velocity product).  Each term is also "
        "derived without Pinocchio from the paper's own inertia matrix (finite differences, "
        "and exactly with sympy): for a mismatch, that reference says which side is right, "
        "and a diagnosis says why.",
        "",
        f"**Verdict: {rep['verdict']}.**",
        "",
    ]
    for name, sec in rep["robots"].items():
        L += [f"## {name}", "", f"{sec['samples']} samples over {sec['parameter_sets']} parameter sets "
              f"(the first is the paper's table).", "", sec["conventions"], ""]  # fmt: skip
        L += ["| quantity | entries | match | mismatch | worst rel. error of the matches |", "|---|---|---|---|---|"]
        for q, c in sec["summary"].items():
            L.append(f"| {q} | {c['match'] + c['mismatch']} | {c['match']} | {c['mismatch']} | "
                     f"{_fmt(sec['worst_relative_error_of_matches'].get(q))} |")  # fmt: skip
        L.append("")
        skew = sec["paper_C_skew_violation"]
        L.append(
            "- Does the paper's C make Ṁ − 2C skew-symmetric?  "
            f"**{'yes' if sec['paper_C_is_skew_consistent'] else 'no'}** "
            f"(max |N + Nᵀ| / max |Ṁ| = {skew:.2e}, N = Ṁ − 2C, Ṁ by finite differences)."
        )
        if "alternative_convention_mismatching_terms" in sec:
            L.append(
                "- Reading the base acceleration as the body-frame components of the world acceleration "
                f"instead of (25) gives {sec['alternative_convention_mismatching_terms']} mismatching terms "
                f"(against {sum(1 for m in sec['mismatches'] if 'terms' in m['quantity'])} with (25)): "
                "the paper's convention is (25)'s."
            )
        fdyn = sec["forward_dynamics"]
        if "max_abs_diff" in fdyn:
            L.append(f"- Whole model, {fdyn['model']}: max |η̇_paper − η̇_mmdyn| = {fdyn['max_abs_diff']:.2e} "
                     f"(η̇ up to {fdyn['max_abs_eta_dot']:.3g}), random states and torques.")  # fmt: skip
        else:
            for k, v in fdyn.items():
                L.append(f"- Whole model, {k}: max |η̇_paper − η̇_mmdyn| = {v['max_abs_diff']:.2e} "
                         f"(η̇ up to {v['max_abs_eta_dot']:.3g}), random states and torques.")  # fmt: skip
        for eng in sec.get("engine", []):
            if "refused" in eng:
                L.append(f"- MuJoCo, {eng['case']}: refused — {eng['refused']}")
            else:
                L.append(f"- MuJoCo, {eng['case']}: M max rel. diff {eng['M_max_rel_diff']:.2e}, "
                         f"bias (C q̇ + G) max rel. diff {eng['bias_max_rel_diff']:.2e} "
                         f"({eng['states']} states).")  # fmt: skip
        L.append("")
        if not sec["mismatches"]:
            L += ["**No mismatches.**", ""]
            continue
        L += ["### Mismatches and their diagnoses", "",
              "| item | max rel. error | independent ref. vs mmdyn / vs paper | diagnosis |",
              "|---|---|---|---|"]  # fmt: skip
        for m in sec["mismatches"]:
            dg = m["diagnosis"]
            text = "**UNDIAGNOSED**" if not dg else f"*{dg['kind']}* ({dg['entries']}): {dg['text']}"
            L.append(f"| {m['quantity']} {m['label']} | {m['max_rel']:.2g} | {_fmt(m['ref_vs_mmdyn'])} / "
                     f"{_fmt(m['ref_vs_paper'])} | {text} |")  # fmt: skip
        L.append("")
        if sec["symbolic_differences"]:
            L += ["Exact coefficients (sympy, from the paper's own M; no Pinocchio):", ""]
            for k, v in sec["symbolic_differences"].items():
                L.append(f"- {k}: printed `{v['printed']}`, derived `{v['derived']}`, "
                         f"printed − derived = `{v['printed_minus_derived']}`")  # fmt: skip
            L.append("")
    return "\n".join(L) + "\n"


def write_report(rep: dict, out_dir: str | Path) -> tuple[Path, Path]:
    """``validation.md`` and ``validation.json`` in ``out_dir``, written atomically."""
    out_dir = Path(out_dir)
    md = io.write_text(out_dir / "validation.md", _markdown(rep))
    js = io.write_json(out_dir / "validation.json", rep)
    return md, js


def _version() -> str:
    from .. import __version__

    return __version__
