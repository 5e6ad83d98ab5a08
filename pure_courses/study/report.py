"""Braking-study outputs: ``conditions.csv``, ``table.md`` (ours next to the published study) and
``sweep.png`` (SPEC §14).

The published values cannot be compared in absolute terms (their J normalisation is unknown and
our parameters are estimates), so every metric is also given as a ratio to HICS-1's best, next to
the published ratio.
"""

from __future__ import annotations

import csv
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from pure_courses.study.braking_data import ConditionResult
from pure_courses.study.sweep import StudyResult

__all__ = [
    "METRICS",
    "PUBLISHED",
    "SCHEME_LABELS",
    "Trends",
    "comparison",
    "table_markdown",
    "trends",
    "write_conditions_csv",
    "write_outputs",
    "write_sweep_png",
]

SCHEME_LABELS = {"hics1": "HICS-1", "hics2": "HICS-2", "hacs1": "HACS-1"}
SENSITIVITY_LABELS = {"hics1": "ν", "hics2": "ν", "hacs1": "ν_P"}

METRICS: tuple[tuple[str, str, str], ...] = (
    ("J", "braking effort J", "{:.3f}"),
    ("rom_deg", "torso ROM (deg)", "{:.1f}"),
    ("max_tau_p_nm", "max interaction moment (N m)", "{:.0f}"),
    ("braking_distance_m", "braking distance (m)", "{:.2f}"),
    ("braking_time_s", "braking time (s)", "{:.2f}"),
)
"""(attribute of :class:`ConditionResult`, label, format) in the order of the published table."""

PUBLISHED: dict[str, dict[str, float]] = {
    "J": {"hics1": 0.064, "hics2": 0.064, "hacs1": 0.039},
    "rom_deg": {"hics1": 14.9, "hics2": 14.9, "hacs1": 9.3},
    "max_tau_p_nm": {"hics1": 50.0, "hics2": 50.0, "hacs1": 18.0},
    "braking_distance_m": {"hics1": 1.0, "hics2": 0.9, "hacs1": 0.78},
    "braking_time_s": {"hics1": 2.2, "hics2": 2.4, "hacs1": 1.4},
}
"""The published simulation study's best condition per scheme (SPEC §14)."""


@dataclass(frozen=True)
class Trends:
    """The published trends, checked on a study (None: the scheme is not in the study).

    Attributes
    ----------
    hacs1_non_increasing : bool or None
        HACS-1's J does not increase with ``nu_P`` (over its feasible conditions).
    hics1_interior_minimum : bool or None
        HICS-1's smallest J is at an interior sensitivity, with larger J on both sides.
    hics2_interior_minimum : bool or None
        Likewise for HICS-2.
    hics2_infeasible_at_high_nu : bool or None
        HICS-2 has infeasible conditions, all above its feasible ones.
    hacs1_best_everywhere : bool or None
        HACS-1's best condition has the smallest J, ROM, interaction moment, braking distance
        and time of the three schemes' best conditions.
    """

    hacs1_non_increasing: bool | None
    hics1_interior_minimum: bool | None
    hics2_interior_minimum: bool | None
    hics2_infeasible_at_high_nu: bool | None
    hacs1_best_everywhere: bool | None


def _interior_minimum(rows: list[ConditionResult]) -> bool | None:
    ok = [r for r in rows if r.feasible]
    if not rows:
        return None
    if len(ok) < 3:
        return False
    k = min(range(len(ok)), key=lambda i: ok[i].J)
    return 0 < k < len(ok) - 1


def trends(study: StudyResult, tol: float = 1e-6) -> Trends:
    """Check the published trends on ``study`` (``tol`` absolute on J)."""
    schemes = study.schemes
    hacs = study.for_scheme("hacs1")
    ok = [r.J for r in hacs if r.feasible]
    non_increasing = all(b <= a + tol for a, b in itertools.pairwise(ok)) if hacs else None
    hics2 = study.for_scheme("hics2")
    if hics2:
        bad = [r.nu for r in hics2 if not r.feasible]
        good = [r.nu for r in hics2 if r.feasible]
        infeasible_high = bool(bad) and (not good or min(bad) > max(good))
    else:
        infeasible_high = None
    best_everywhere = None
    if {"hics1", "hics2", "hacs1"} <= set(schemes):
        bests = {s: study.best(s) for s in ("hics1", "hics2", "hacs1")}
        if bests["hacs1"] is None:
            best_everywhere = False
        else:
            h = bests["hacs1"]
            others = [b for s, b in bests.items() if s != "hacs1" and b is not None]
            best_everywhere = all(
                getattr(h, m) < getattr(o, m) for m, _, _ in METRICS for o in others
            )
    return Trends(
        hacs1_non_increasing=non_increasing,
        hics1_interior_minimum=_interior_minimum(study.for_scheme("hics1")),
        hics2_interior_minimum=_interior_minimum(hics2),
        hics2_infeasible_at_high_nu=infeasible_high,
        hacs1_best_everywhere=best_everywhere,
    )


def comparison(study: StudyResult) -> dict[str, dict[str, dict[str, float]]]:
    """Per metric and scheme: ours, published, our ratio and the published ratio to HICS-1.

    Returns ``{metric: {scheme: {"ours", "published", "ratio", "published_ratio"}}}``; values
    are NaN where a scheme has no feasible condition or HICS-1 is not in the study.
    """
    ref = study.best("hics1")
    out: dict[str, dict[str, dict[str, float]]] = {}
    for metric, _, _ in METRICS:
        out[metric] = {}
        for scheme in study.schemes:
            best = study.best(scheme)
            ours = getattr(best, metric) if best is not None else math.nan
            base = getattr(ref, metric) if ref is not None else math.nan
            pub = PUBLISHED[metric].get(scheme, math.nan)
            pub_base = PUBLISHED[metric]["hics1"]
            out[metric][scheme] = {
                "ours": ours,
                "published": pub,
                "ratio": ours / base if base else math.nan,
                "published_ratio": pub / pub_base,
            }
    return out


def _fmt(value: float, fmt: str) -> str:
    return "—" if not math.isfinite(value) else fmt.format(value)


def _yes_no(value: bool | None) -> str:
    return "n/a" if value is None else ("yes" if value else "no")


def _normalisation_lines(study: StudyResult, comp: dict) -> list[str]:
    """How our J is normalised, and how far from the published values it lands (in numbers)."""
    prof = study.profile
    factors = []
    for scheme in study.schemes:
        c = comp["J"][scheme]
        best = study.best(scheme)
        if best is None or not math.isfinite(c["ours"]) or not c["published"]:
            continue
        per_s = c["ours"] / best.braking_time_s if best.braking_time_s else math.nan
        factors.append(
            f"{SCHEME_LABELS.get(scheme, scheme)} {c['ours'] / c['published']:.1f}× "
            f"(J per second of braking {per_s:.3f})"
        )
    return [
        "",
        "## How J is normalised here, and why it differs from the published J",
        "",
        "- Each term of J is a squared state or input over the square of the rider's own bound "
        f"(ζ over ζ_ROM = {math.degrees(prof.lean_rom_rad):.1f}°, ζ̇ over ζ̇_max, φ − φ_0 over "
        "φ_max = braking lane / r, τ_R over τ_R,max), so a term is 1 while it sits at its bound; "
        "J integrates their sum over the braking (raw J, not divided by the braking time), so it "
        "is in seconds of 'time at the bounds'.",
        "- The published study does not state its normalisation (SPEC §14). Scaling by other "
        "bounds (its rider's, or ranges rather than squares), another φ_max, or a per-second "
        "J changes J by such factors, which is why ours is larger: ours / published = "
        + ("; ".join(factors) if factors else "n/a")
        + ".",
        "- So compare J (and every metric) as the ratio to HICS-1's best, next to the published "
        "ratio, as the table does: the orderings and ratios are what the study can check.",
    ]


def table_markdown(study: StudyResult) -> str:
    """The best condition per scheme in the layout of the published table, with the published
    values and both ratios to HICS-1's best, the trends, feasibility and the formulation."""
    cfg, prof = study.config, study.profile
    schemes = study.schemes
    comp = comparison(study)
    head = ["metric"]
    for s in schemes:
        lab = SCHEME_LABELS.get(s, s)
        head += [lab, "published"]
        if s != "hics1":
            head += ["ratio", "published ratio"]
    lines = [
        "# Braking study: best condition per scheme",
        "",
        f"Rider `{prof.name}` ({prof.mass_kg:g} kg, {prof.height_m:g} m); braking from "
        f"{cfg.cruise_speed_mps:g} m/s to rest. Ratios are to HICS-1's best condition.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    row = ["best sensitivity"]
    for s in schemes:
        best = study.best(s)
        row.append(f"{SENSITIVITY_LABELS.get(s, 'ν')} = {best.nu:g}" if best else "none feasible")
        row.append("")
        if s != "hics1":
            row += ["", ""]
    lines.append("| " + " | ".join(row) + " |")
    for metric, label, fmt in METRICS:
        row = [label]
        for s in schemes:
            c = comp[metric][s]
            row += [_fmt(c["ours"], fmt), _fmt(c["published"], fmt)]
            if s != "hics1":
                row += [_fmt(c["ratio"], "{:.2f}"), _fmt(c["published_ratio"], "{:.2f}")]
        lines.append("| " + " | ".join(row) + " |")
    lines += _normalisation_lines(study, comp)
    tr = trends(study)
    lines += [
        "",
        "## Published trends, checked on this study",
        "",
        f"- HACS-1: J non-increasing in ν_P: **{_yes_no(tr.hacs1_non_increasing)}**",
        f"- HICS-1: J dips then rises (interior minimum): **{_yes_no(tr.hics1_interior_minimum)}**",
        f"- HICS-2: J dips then rises (interior minimum): **{_yes_no(tr.hics2_interior_minimum)}**",
        f"- HICS-2: infeasible at high ν: **{_yes_no(tr.hics2_infeasible_at_high_nu)}**",
        f"- HACS-1's best has the smallest J, ROM, moment, distance and time: "
        f"**{_yes_no(tr.hacs1_best_everywhere)}**",
        "",
        "## Feasibility",
        "",
    ]
    for s in schemes:
        rows = study.for_scheme(s)
        bad = [r for r in rows if not r.feasible]
        text = f"- {SCHEME_LABELS.get(s, s)}: {len(rows) - len(bad)} of {len(rows)} feasible"
        if bad:
            text += "; " + "; ".join(f"{r.nu:g}: cannot {r.failed} ({r.reason})" for r in bad)
        lines.append(text)
    lines += [
        "",
        "## J by sensitivity",
        "",
        "| sensitivity | " + " | ".join(SCHEME_LABELS.get(s, s) for s in schemes) + " |",
        "|---|" + "---|" * len(schemes),
    ]
    by_nu = {(r.scheme, r.nu): r for r in study.results}
    for nu in sorted({r.nu for r in study.results}):
        cells = []
        for s in schemes:
            r = by_nu.get((s, nu))
            cells.append(
                "" if r is None else (f"{r.J:.4f}" if r.feasible else f"cannot {r.failed}")
            )
        lines.append(f"| {nu:g} | " + " | ".join(cells) + " |")
    hip = (
        f"{cfg.hip_torque_max_nm:g} N m (override)"
        if cfg.hip_torque_max_nm is not None
        else f"{prof.torso.max_torque_nm:g} N m"
    )
    weights = "Simpson" if cfg.collocation == "hermite-simpson" else "trapezoid"
    lines += [
        "",
        "## Formulation",
        "",
        f"- Sagittal closed loop: nominal LQR gains fixed, the rider's hip torque free; "
        f"{cfg.collocation} collocation, {cfg.intervals} intervals over the free final time "
        f"T ∈ [{cfg.t_min_s:g}, {cfg.t_max_s:g}] s; CasADi + IPOPT.",
        "- Friction off and the PI loop left out (the reference model is then tracked exactly); "
        "the 10 Hz TES low-pass is left out (the controller sees τ_p = −τ_R); the control law "
        "acts continuously (no 200 Hz zero-order hold).",
        "- Steady cruise solved inside the problem (all accelerations zero); end at rest with "
        "all accelerations zero; the hip torque may jump at the red light.",
        f"- Raw J = ∫(ŝᵀQŝ + ûᵀRû)dt with {weights} weights (SPEC §10): ζ_ROM = "
        f"{math.degrees(prof.lean_rom_rad):.1f}°, ζ̇_max = "
        f"{math.degrees(prof.torso.max_lean_rate_rad_s):.0f}°/s, τ_R,max = "
        f"{prof.torso.max_torque_nm:g} N m, φ_max = {cfg.lane_length_m:g} m / r.",
        f"- Bounds: lean ∈ [−{math.degrees(prof.torso.lean_backward_rad):.0f}°, "
        f"+{math.degrees(prof.torso.lean_forward_rad):.0f}°], |τ_R| ≤ {hip}, |τ| ≤ "
        "single-axis motor limit, |θ| ≤ "
        f"{cfg.fall_tilt_deg:g}° (fall); τ_p,ref = {prof.tau_p_ref_nm:.1f} N m.",
        "- Braking distance and time: to the first instant the speed is below "
        f"{cfg.stop_speed_mps:g} m/s; ROM = max ζ − min ζ; moment = max |τ_p| = max |τ_R|.",
        "",
        f"Wall time {study.wall_time_s:.1f} s for {len(study.results)} conditions.",
        "",
    ]
    return "\n".join(lines)


def write_conditions_csv(study: StudyResult, path: str | Path) -> Path:
    """One row per scheme x sensitivity (the fields of :attr:`ConditionResult.CSV_FIELDS`)."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=ConditionResult.CSV_FIELDS)
        writer.writeheader()
        for r in study.results:
            row = r.row()
            for k, v in row.items():
                if isinstance(v, float):
                    row[k] = "" if math.isnan(v) else f"{v:.6g}"
            writer.writerow(row)
    return path


def write_sweep_png(study: StudyResult, path: str | Path) -> Path:
    """J against sensitivity per scheme, and each scheme's best trajectory: tilt and lean,
    torques, position and speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
    ax_j, ax_ang, ax_tq, ax_pos = axes.ravel()
    colours = {"hics1": "tab:blue", "hics2": "tab:orange", "hacs1": "tab:green"}
    for s in study.schemes:
        rows = study.for_scheme(s)
        c = colours.get(s)
        lab = SCHEME_LABELS.get(s, s)
        ok = [r for r in rows if r.feasible]
        ax_j.plot([r.nu for r in ok], [r.J for r in ok], "o-", color=c, label=lab)
        bad = [r for r in rows if not r.feasible]
        if bad:
            ax_j.plot([r.nu for r in bad], [0.0] * len(bad), "x", color=c, ms=9)
        best = study.best(s)
        if best is None or best.trajectory is None:
            continue
        tr = best.trajectory
        sens = f"{lab} ({SENSITIVITY_LABELS.get(s, 'ν')} = {best.nu:g})"
        ax_ang.plot(tr.t, [math.degrees(v) for v in tr.x[:, 1]], "--", color=c)
        ax_ang.plot(tr.t, [math.degrees(v) for v in tr.x[:, 2]], "-", color=c, label=sens)
        ax_tq.plot(tr.t, -tr.tau_R, "-", color=c, label=f"{sens}: τ_p = −τ_R")
        ax_tq.plot(tr.t, tr.tau, ":", color=c)
        ax_pos.plot(tr.t, tr.position_m, "-", color=c, label=sens)
        ax_pos.plot(tr.t, tr.speed_mps, "--", color=c)
    ax_j.set(xlabel="sensitivity (ν or ν_P)", ylabel="J", title="braking effort J (x: infeasible)")
    ax_ang.set(xlabel="t [s]", ylabel="deg", title="lean ζ (solid) and tilt θ (dashed)")
    ax_tq.set(
        xlabel="t [s]", ylabel="N m", title="interaction moment (solid), drive torque (dotted)"
    )
    ax_pos.set(xlabel="t [s]", ylabel="m, m/s", title="position (solid) and speed (dashed)")
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Braking study — rider {study.profile.name}")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_outputs(study: StudyResult, out_dir: str | Path, plot: bool = True) -> list[Path]:
    """Write ``conditions.csv``, ``table.md`` and (with ``plot``) ``sweep.png`` into
    ``out_dir`` (created if missing); returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [write_conditions_csv(study, out / "conditions.csv")]
    table = out / "table.md"
    table.write_text(table_markdown(study), encoding="utf-8")
    paths.append(table)
    if plot:
        paths.append(write_sweep_png(study, out / "sweep.png"))
    return paths
