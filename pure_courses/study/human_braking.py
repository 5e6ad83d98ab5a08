"""The human braking study: a cohort rides the braking protocol on PURE.

Each individual of the cohort files (:mod:`pure_courses.cohort`) is turned into a rider profile,
optionally tuned first (:func:`pure_courses.tune.tune`, HACS-3 by default, on the braking and a
navigation course), and rides the braking test ``trials`` times (seeds from the individual's
seed). Per group (able-bodied / wheelchair user × novice / experienced) it reports mean ± sd of
braking effort J, torso ROM, max interaction moment, braking distance and time over the
individuals' means, as the study does. Outputs: ``trials.csv`` (one row per trial),
``table.md`` and ``human-braking.png`` (one panel per metric, the individuals' points over the
group's mean ± sd).
"""

from __future__ import annotations

import csv
import multiprocessing as mp
import statistics
from dataclasses import dataclass
from pathlib import Path

from pure_courses.cohort import load_cohorts

__all__ = ["METRICS", "StudyOutcome", "run_human_braking"]

METRICS = {
    "braking_effort": "braking effort J",
    "torso_rom_deg": "torso ROM (deg)",
    "max_phri_nm": "max interaction moment (N m)",
    "braking_distance_m": "braking distance (m)",
    "braking_time_s": "braking time (s)",
}
TUNE_COURSES = ("braking", "turn-left-0.9")
COLUMNS = (
    "cohort",
    "id",
    "group",
    "experience",
    "sex",
    "trial",
    "seed",
    "completed",
    "in_lane",
    "braked_on",
    *METRICS,
)


@dataclass
class StudyOutcome:
    rows: list[dict]
    table: Path
    csv: Path
    figure: Path


def _individual(task: tuple) -> list[dict]:
    from pure_courses.runner import build_simulation, resolve_course
    from pure_courses.scoring import ScoreKeeper

    cohort, ind, scheme, trials, tune_dir, budget = task
    profile = ind.profile()
    if tune_dir is not None:
        import yaml

        from pure_courses.tune import tune

        src = Path(tune_dir) / f"{ind.id}.yaml"
        src.write_text(yaml.safe_dump(profile.to_dict(), sort_keys=False))
        profile = tune(
            str(src),
            scheme,
            TUNE_COURSES,
            1,
            budget,
            1,
            src.with_name(f"{ind.id}-tuned.yaml"),
            ind.seed,
        ).profile
    course = resolve_course("braking")
    rows = []
    for k in range(trials):
        seed = ind.seed * 100 + k
        sim = build_simulation(course, profile, scheme, None, seed)
        keeper = ScoreKeeper.for_simulation(sim, {})
        sim.add_observer(keeper)
        sim.run()
        card = keeper.card
        row = dict(
            cohort=cohort,
            id=ind.id,
            group=ind.group,
            experience=ind.experience,
            sex=ind.sex,
            trial=k + 1,
            seed=seed,
            completed=card.completed,
            in_lane=not any(i.kind == "tape_crossing" for i in card.infractions),
            # "light": braked on seeing red; "lane": the lane ran out first (the rider's check)
            braked_on=getattr(sim.policy.human, "cue", None) or "",
        )
        row.update({m: card.metrics.get(m) for m in METRICS})
        rows.append(row)
    return rows


def run_human_braking(
    cohort_files: list[str],
    out: str | Path,
    trials: int = 3,
    scheme: str = "hacs3",
    tune_first: bool = False,
    tune_budget: int = 8,
    jobs: int = 1,
    on_individual=None,
) -> StudyOutcome:
    """Run the study; see the module docstring."""
    cohorts = load_cohorts(cohort_files)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tune_dir = None
    if tune_first:
        tune_dir = out / "tuned"
        tune_dir.mkdir(exist_ok=True)
    tasks = [
        (c.name, ind, scheme, trials, tune_dir, tune_budget)
        for c in cohorts
        for ind in c.individuals
    ]
    rows: list[dict] = []
    if jobs > 1:
        with mp.get_context("fork").Pool(jobs) as pool:
            for i, r in enumerate(pool.imap(_individual, tasks), 1):
                rows.extend(r)
                if on_individual:
                    on_individual(i, len(tasks), r)
    else:
        for i, task in enumerate(tasks, 1):
            r = _individual(task)
            rows.extend(r)
            if on_individual:
                on_individual(i, len(tasks), r)
    csv_path = out / "trials.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    per_ind = _per_individual(rows)
    table = out / "table.md"
    table.write_text(_table(per_ind, rows, scheme, trials, tune_first))
    figure = _figure(per_ind, out / "human-braking.png", scheme)
    return StudyOutcome(rows, table, csv_path, figure)


def _per_individual(rows: list[dict]) -> dict[str, dict]:
    """Each individual's mean of each metric over its completed trials, with its group."""
    out: dict[str, dict] = {}
    for r in rows:
        d = out.setdefault(r["id"], {"group": _group_of(r), "rows": []})
        d["rows"].append(r)
    for d in out.values():
        d["on_light"] = sum(r.get("braked_on") == "light" for r in d["rows"]) / len(d["rows"])
        for m in METRICS:
            vals = [r[m] for r in d["rows"] if r[m] is not None]
            d[m] = statistics.mean(vals) if vals else None
    return out


def _group_of(r: dict) -> str:
    g = "AB" if r["group"] == "able_bodied" else "MWCU"
    return f"{g} {r['experience']}"


def _stats(vals: list[float]) -> str:
    if not vals:
        return "–"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    return f"{statistics.mean(vals):.3g} ± {sd:.2g}"


def _table(per_ind, rows, scheme, trials, tuned) -> str:
    groups = sorted({d["group"] for d in per_ind.values()})
    lines = [
        f"# Human braking study ({scheme.upper()}, {trials} trial(s) each"
        f"{', sensitivities tuned per individual' if tuned else ', profile sensitivities'})",
        "",
        "Mean ± sd over the individuals' means (completed trials only). In lane: no tape"
        " crossing; braked on red: the stop began on seeing the light (otherwise the rider's"
        " lane check began it before the light turned red).",
        "",
        "| group | n | completed | in lane | braked on red | "
        + " | ".join(METRICS.values())
        + " |",
        "|---" * (5 + len(METRICS)) + "|",
    ]
    for g in groups:
        ids = [i for i, d in per_ind.items() if d["group"] == g]
        done = [r for r in rows if _group_of(r) == g]
        ok = sum(bool(r["completed"]) for r in done)
        cells = [_stats([per_ind[i][m] for i in ids if per_ind[i][m] is not None]) for m in METRICS]
        lane = sum(bool(r["in_lane"]) for r in done)
        red = sum(r["braked_on"] == "light" for r in done)
        counts = f"{ok}/{len(done)} | {lane}/{len(done)} | {red}/{len(done)}"
        lines.append(f"| {g} | {len(ids)} | {counts} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _figure(per_ind, path: Path, scheme: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = sorted({d["group"] for d in per_ind.values()})
    fig, axes = plt.subplots(1, len(METRICS), figsize=(3.1 * len(METRICS), 3.6))
    for ax, (m, label) in zip(axes, METRICS.items(), strict=True):
        for x, g in enumerate(groups):
            inds = [d for d in per_ind.values() if d["group"] == g and d[m] is not None]
            vals = [d[m] for d in inds]
            if not vals:
                continue
            for k, d in enumerate(inds):
                # Filled: most trials' stop began on the red light; hollow: on the lane check.
                face = f"C{x}" if d["on_light"] > 0.5 else "none"
                xk = x + 0.08 * (k - (len(vals) - 1) / 2)
                ax.plot([xk], [d[m]], "o", color=f"C{x}", mfc=face, alpha=0.8, ms=5)
            sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
            ax.errorbar(
                [x + 0.35], [statistics.mean(vals)], yerr=[sd], fmt="s", color="k", capsize=4
            )
        ax.set_xticks(range(len(groups)), groups, rotation=20, fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.set_xlim(-0.5, len(groups) - 0.2)
    fig.suptitle(
        f"Human braking study ({scheme.upper()}): individuals (dots: filled = stop began on the"
        " red light, hollow = on the rider's lane check), mean ± sd (black)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
