"""Per-rider tuning of a scheme's sensitivities: what the study's training session does.

:func:`tune` searches the scheme's sensitivities (each in [0, 1]) for one rider with optuna's
TPE sampler (seeded), maximising the mean score over scored runs (every listed course, a few
seeds each), ties broken by the route's lateral error and the braking effort. The study lives in SQLite next to the output (``<out stem>.db``), so a second call
with the same output continues it up to the new budget. The profile's own sensitivities are the
first trial, so the result is never worse than the defaults on the tuning courses. It writes the
profile with the best values under ``human.tuned.<scheme>`` (runs with that scheme use them) and a
plot of the search (``<out stem>.png``).
"""

from __future__ import annotations

import multiprocessing as mp
import statistics
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from pure_courses.body import RiderProfile, load_profile, parse_profile
from pure_courses.body.human import HumanSection
from pure_courses.control.schemes import SchemeError, run_sensitivities
from pure_courses.errors import PureCoursesError

__all__ = ["DEFAULT_COURSES", "TuneResult", "mean_score", "tune", "with_tuned"]

DEFAULT_COURSES = ("braking", "turn-left-0.9", "slalom", "projected-sweep")
SEED_BASE = 1000  # trial seeds are SEED_BASE + i: the same runs for every candidate
# Ties of the score (it saturates at 100 on easy courses) are broken by how the ride went: the
# objective is mean score - TIE_LATERAL_PER_M x route RMS lateral error [m] - TIE_EFFORT x
# braking effort J, at most ~2 points (an infraction costs 5-20).
TIE_LATERAL_PER_M = 10.0
TIE_EFFORT = 1.0


@dataclass
class TuneResult:
    profile: RiderProfile
    best: dict[str, float]
    best_score: float  # mean score of the best candidate
    default_score: float  # ... and of the profile's own sensitivities
    best_objective: float  # score minus the tie-break terms
    default_objective: float
    trials: int
    out: Path
    plot: Path
    storage: Path


def _run(args: tuple) -> tuple[float, float]:
    """(score, tie-break penalty) of one run."""
    from pure_courses.runner import build_simulation, resolve_course
    from pure_courses.scoring import ScoreKeeper

    profile, scheme, sens, course, seed = args
    sim = build_simulation(resolve_course(course), profile, scheme, sens, seed)
    keeper = ScoreKeeper.for_simulation(sim, {})
    sim.add_observer(keeper)
    sim.run()
    card = keeper.card
    lateral = card.metrics.get("route_rms_lateral_m") or 0.0
    effort = card.metrics.get("braking_effort") or 0.0
    return float(card.score), TIE_LATERAL_PER_M * lateral + TIE_EFFORT * effort


def _runs(profile, scheme, sens, courses, trials, pool) -> list[tuple[float, float]]:
    jobs = [(profile, scheme, sens, c, SEED_BASE + i) for c in courses for i in range(trials)]
    return pool.map(_run, jobs) if pool is not None else [_run(j) for j in jobs]


def mean_score(
    profile: RiderProfile,
    scheme: str,
    sens: dict[str, float] | None,
    courses: tuple[str, ...],
    trials: int,
    pool=None,
) -> float:
    """Mean score of ``profile`` over ``courses`` x ``trials`` seeds (``sens`` overrides)."""
    return statistics.mean(s for s, _ in _runs(profile, scheme, sens, courses, trials, pool))


def with_tuned(profile: RiderProfile, scheme: str, best: dict[str, float]) -> RiderProfile:
    """``profile`` with ``human.tuned.<scheme>`` set to ``best``."""
    section = profile.human or HumanSection()
    tuned = dict(section.tuned)
    tuned[scheme.lower()] = tuple(sorted(best.items()))
    return replace(profile, human=replace(section, tuned=tuple(sorted(tuned.items()))))


def _check(courses, budget, trials, jobs) -> None:
    if not courses:
        raise PureCoursesError("--courses: give at least one course")
    if budget <= 0:
        raise PureCoursesError(f"--budget: expected a whole number >= 1, got {budget}")
    if trials <= 0:
        raise PureCoursesError(f"--trials: expected a whole number >= 1, got {trials}")
    if jobs <= 0:
        raise PureCoursesError(f"--jobs: expected a whole number >= 1, got {jobs}")


def tune(
    rider: str,
    scheme: str = "hacs3",
    courses: tuple[str, ...] = DEFAULT_COURSES,
    trials: int = 2,
    budget: int = 20,
    jobs: int = 1,
    out: str | Path | None = None,
    seed: int = 0,
    on_trial: Callable[[int, float, float], None] | None = None,
) -> TuneResult:
    """Tune ``scheme``'s sensitivities for ``rider`` (a profile name or file).

    Parameters
    ----------
    courses : courses (names or files) scored, ``trials`` seeds each, per candidate.
    budget : total number of candidates of the study (a resumed study runs only the rest).
    jobs : worker processes for a candidate's runs.
    out : the tuned profile's file (default ``tuned/<rider>-<scheme>.yaml``).
    on_trial : ``on_trial(done, score, best)`` after each candidate (progress).
    """
    import optuna

    from pure_courses.runner import resolve_course

    _check(courses, budget, trials, jobs)
    profile = load_profile(rider)
    try:
        names = run_sensitivities(scheme)
    except SchemeError as err:
        raise PureCoursesError(f"--scheme: {err}") from None
    for c in courses:
        resolve_course(c)  # a bad course name fails here, in one line
    scheme = scheme.lower()
    out = Path(out or f"tuned/{profile.name}-{scheme}.yaml")
    out.parent.mkdir(parents=True, exist_ok=True)
    storage = out.with_suffix(".db")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=f"{profile.name}|{scheme}|{','.join(courses)}|{trials}",
        storage=f"sqlite:///{storage}",
        sampler=optuna.samplers.TPESampler(seed=seed, n_startup_trials=min(8, budget)),
        direction="maximize",
        load_if_exists=True,
    )
    defaults = {k: getattr(profile.sensitivities, k) for k in names}
    defaults.update(profile.human.tuned_for(scheme) if profile.human else {})
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not done:
        study.enqueue_trial(defaults)
    ctx = mp.get_context("fork")
    pool = ctx.Pool(jobs) if jobs > 1 else None

    def objective(trial) -> float:
        sens = {k: trial.suggest_float(k, 0.0, 1.0) for k in names}
        runs = _runs(profile, scheme, sens, courses, trials, pool)
        score = statistics.mean(s for s, _ in runs)
        trial.set_user_attr("score", score)
        return score - statistics.mean(t for _, t in runs)

    def callback(st, trial) -> None:
        if on_trial is not None:
            n = len([t for t in st.trials if t.state == optuna.trial.TrialState.COMPLETE])
            on_trial(n, trial.user_attrs["score"], st.best_trial.user_attrs["score"])

    try:
        remaining = budget - len(done)
        if remaining > 0:
            study.optimize(objective, n_trials=remaining, callbacks=[callback])
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    first = complete[0]
    best = {k: round(v, 4) for k, v in study.best_params.items()}
    tuned = with_tuned(profile, scheme, best)
    best_score = study.best_trial.user_attrs["score"]
    _write_profile(tuned, out, scheme, courses, trials, len(complete), best_score)
    plot = _plot(complete, names, out.with_suffix(".png"), profile.name, scheme)
    return TuneResult(
        profile=parse_profile(tuned.to_dict(), source=str(out)),
        best=best,
        best_score=best_score,
        default_score=first.user_attrs["score"],
        best_objective=study.best_value,
        default_objective=first.value,
        trials=len(complete),
        out=out,
        plot=plot,
        storage=storage,
    )


def _write_profile(profile, out: Path, scheme, courses, trials, n, best_score) -> None:
    head = (
        f"# Rider profile (SPEC.md §6.1) tuned by `pure-courses tune`: {scheme} sensitivities\n"
        f"# searched over {', '.join(courses)} ({trials} seed(s) each), {n} candidates, best mean\n"
        f"# score {best_score:.1f}. Runs with {scheme} use human.tuned.{scheme}.\n"
    )
    out.write_text(head + yaml.safe_dump(profile.to_dict(), sort_keys=False, allow_unicode=True))


def _plot(trials, names, path: Path, rider: str, scheme: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = [t.user_attrs["score"] for t in trials]
    objective = [t.value for t in trials]
    best = [max(values[: i + 1]) for i in range(len(values))]
    fig, axes = plt.subplots(1, 1 + len(names), figsize=(4 + 3 * len(names), 3.4))
    ax = axes[0]
    ax.plot(range(len(values)), values, "o", ms=4, color="0.5", label="candidate")
    ax.plot(range(len(values)), best, "-", color="C3", label="best score so far")
    ax.plot(range(len(values)), objective, ".", color="C2", ms=4, label="objective (tie-broken)")
    ax.plot([0], [values[0]], "s", color="C0", ms=7, label="profile defaults")
    ax.set(xlabel="candidate", ylabel="mean score", title=f"{rider} · {scheme}")
    ax.legend(fontsize=8, loc="lower right")
    i_best = objective.index(max(objective))
    for ax, name in zip(axes[1:], names, strict=True):
        xs = [t.params[name] for t in trials]
        ax.scatter(xs, values, c=range(len(values)), cmap="viridis", s=14)
        ax.plot([xs[i_best]], [values[i_best]], "*", color="C3", ms=12)
        ax.set(xlabel=name, title=f"{name} (colour: order)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
