"""Sweeps of the braking study: one continuation chain per scheme along its sensitivity grid, the
chains in worker processes (:func:`run_study`)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from pure_courses.body import RiderProfile, load_profile
from pure_courses.study.braking import BrakingProblem
from pure_courses.study.braking_data import ConditionResult, StudyConfig
from pure_courses.study.options import DEFAULT_GRID, STUDY_SCHEMES

__all__ = ["StudyResult", "run_study", "solve_chain"]


def solve_chain(
    scheme: str,
    nus: Sequence[float],
    profile: RiderProfile | None = None,
    config: StudyConfig | None = None,
) -> list[ConditionResult]:
    """Solve ``nus`` of one scheme by continuation.

    Forward, each condition warm-started from the previous feasible one; then backward, each
    re-solved from its successor's solution, keeping the lower J. The backward pass matters:
    HICS-2 has several local optima and a one-way continuation can follow a poorer branch for a
    few conditions. Iterations and solve times add up over both passes.

    Parameters
    ----------
    scheme : str
        A study scheme (or ``baseline``).
    nus : sequence of float
        Sensitivities, in the order to continue along (normally increasing).
    profile : RiderProfile, optional
        Rider (default nominal).
    config : StudyConfig, optional

    Returns
    -------
    list of ConditionResult
        In the order of ``nus``.
    """
    prob = BrakingProblem(scheme, profile, config)
    out: list[ConditionResult] = []
    warm: ConditionResult | None = None
    for nu in nus:
        res = prob.solve(nu, warm)
        warm = res if res.feasible else warm
        out.append(res)
    for i in range(len(out) - 2, -1, -1):
        nxt, cur = out[i + 1], out[i]
        if not nxt.feasible or cur.failed == "cruise":
            continue
        res = prob.solve(cur.nu, nxt)
        res.iterations += cur.iterations
        res.solve_time_s += cur.solve_time_s
        if res.feasible and (not cur.feasible or res.J < cur.J - 1e-9):
            out[i] = res
        else:
            cur.iterations, cur.solve_time_s = res.iterations, res.solve_time_s
    return out


def _chain_task(args: tuple[str, list[float], RiderProfile, StudyConfig]):
    scheme, nus, profile, config = args
    return solve_chain(scheme, nus, profile, config)


@dataclass
class StudyResult:
    """All conditions of a study, in scheme then sensitivity order."""

    results: list[ConditionResult]
    config: StudyConfig
    profile: RiderProfile
    wall_time_s: float = 0.0

    def for_scheme(self, scheme: str) -> list[ConditionResult]:
        """The conditions of ``scheme`` by increasing sensitivity."""
        return [r for r in self.results if r.scheme == scheme]

    def best(self, scheme: str) -> ConditionResult | None:
        """The feasible condition of ``scheme`` with the smallest J (None if none)."""
        ok = [r for r in self.for_scheme(scheme) if r.feasible]
        return min(ok, key=lambda r: r.J) if ok else None

    @property
    def schemes(self) -> list[str]:
        """The schemes of the study, in the requested order."""
        return list(dict.fromkeys(r.scheme for r in self.results))


def run_study(
    schemes: Iterable[str] = STUDY_SCHEMES,
    grid: Sequence[float] = DEFAULT_GRID,
    profile: RiderProfile | None = None,
    config: StudyConfig | None = None,
    jobs: int | None = None,
    progress: Callable[[ConditionResult], None] | None = None,
) -> StudyResult:
    """Run the braking study: every scheme at every sensitivity of ``grid``.

    Parameters
    ----------
    schemes : iterable of str
        Study schemes (``hics1``, ``hics2``, ``hacs1``).
    grid : sequence of float
        Sensitivities in [0, 1].
    profile : RiderProfile, optional
        Rider whose body and bounds are used (default nominal).
    config : StudyConfig, optional
    jobs : int, optional
        Worker processes (default: ``min(2, cpu count)``); 1 runs in this process.
    progress : callable, optional
        Called with each finished condition.

    Returns
    -------
    StudyResult
        Every condition (scheme-major, then by sensitivity) and the wall time.

    Notes
    -----
    One continuation chain (:func:`solve_chain`) per scheme; with ``jobs > 1`` the chains run
    in worker processes (3 chains on 2 workers take about two chains' time).
    """
    t0 = time.perf_counter()
    profile = profile or load_profile("nominal")
    config = config or StudyConfig()
    schemes = list(schemes)
    jobs = jobs if jobs is not None else min(2, os.cpu_count() or 1)
    # One continuation chain per scheme (splitting a chain would lose its backward pass).
    tasks = [(s, sorted(grid)) for s in schemes]
    results: list[ConditionResult] = []
    if jobs <= 1:
        for scheme, nus in tasks:
            for res in solve_chain(scheme, nus, profile, config):
                results.append(res)
                if progress:
                    progress(res)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            for chain in pool.map(_chain_task, [(s, n, profile, config) for s, n in tasks]):
                for res in chain:
                    results.append(res)
                    if progress:
                        progress(res)
    rank = {s: i for i, s in enumerate(schemes)}
    results.sort(key=lambda r: (rank[r.scheme], r.nu))
    return StudyResult(results, config, profile, time.perf_counter() - t0)
