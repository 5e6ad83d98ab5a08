"""Cost and fidelity of the braking study (SPEC §14).

    .venv/bin/python benchmarks/bench_study.py [--repeat 3] [--quick]

Prints: wall time of the full 33-condition study (1 and 2 worker processes, median of
``--repeat`` runs) and the per-condition median solve time; the best condition per scheme next
to the published values and ratios; the mesh and transcription study (trapezoidal vs
Hermite–Simpson, J and time per solve); the cross-check of each best trajectory through the 200 Hz
simulator; and two investigations of the HICS-2 trend (hip-torque bound at tau_p_ref,
sensitivities beyond 1).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from pure_courses.body import load_profile
from pure_courses.study.braking import BrakingProblem, StudyConfig
from pure_courses.study.crosscheck import replay
from pure_courses.study.report import METRICS, PUBLISHED, SCHEME_LABELS, comparison, trends
from pure_courses.study.sweep import run_study, solve_chain

SCHEMES = ("hics1", "hics2", "hacs1")


def _timing(repeat: int) -> object:
    print("full study, 33 conditions (median of", repeat, "runs)")
    study = None
    for jobs in (1, 2):
        walls, per = [], []
        for _ in range(repeat):
            study = run_study(jobs=jobs)
            walls.append(study.wall_time_s)
            per += [r.solve_time_s for r in study.results]
        print(
            f"  jobs={jobs}: wall {statistics.median(walls):5.2f} s "
            f"(min {min(walls):.2f}, max {max(walls):.2f}); per-condition solve median "
            f"{statistics.median(per) * 1e3:.0f} ms, max {max(per) * 1e3:.0f} ms"
        )
    its = [r.iterations for r in study.results]
    print(f"  IPOPT iterations per condition (both passes): median {statistics.median(its):.0f}")
    return study


def _comparison(study) -> None:
    comp = comparison(study)
    print("\nbest condition per scheme: ours (published) | ratio to HICS-1 (published ratio)")
    for s in SCHEMES:
        b = study.best(s)
        print(f"  {SCHEME_LABELS[s]} best at {b.nu:g}")
    for metric, label, fmt in METRICS:
        cells = []
        for s in SCHEMES:
            c = comp[metric][s]
            cells.append(
                f"{fmt.format(c['ours'])} ({fmt.format(c['published'])}) | "
                f"{c['ratio']:.2f} ({c['published_ratio']:.2f})"
            )
        print(f"  {label:<30} " + "   ".join(cells))
    print("  trends:", trends(study))
    for s in SCHEMES:
        print(f"  J {s}: " + " ".join(f"{r.J:.4f}" for r in study.for_scheme(s)))


def _mesh() -> None:
    print("\nmesh and transcription: J of the best conditions, time per cold solve")
    cases = (("hics1", 0.9), ("hics2", 1.0), ("hacs1", 1.0))
    for collocation, rates in (("trapezoidal", (4, 10, 20, 40)), ("hermite-simpson", (4, 10, 20))):
        for nps in rates:
            cfg = StudyConfig(nodes_per_second=nps, collocation=collocation)
            cells, times = [], []
            for scheme, nu in cases:
                prob = BrakingProblem(scheme, config=cfg)
                t0 = time.perf_counter()
                res = prob.solve(nu)
                times.append(time.perf_counter() - t0)
                cells.append(f"{scheme} {res.J:.4f}")
            print(
                f"  {collocation:<15} {nps:>3}/s (N={cfg.intervals:>3}): "
                + ", ".join(cells)
                + f"   {statistics.median(times) * 1e3:.0f} ms/solve"
            )


def _cross_check(study) -> None:
    print("\ncross-check: best trajectories replayed at 200 Hz (RK4, BalancePlane, PI off)")
    for s in SCHEMES:
        best = study.best(s)
        for gains, name in (((150.0, 15.0), "torso stabiliser"), ((0.0, 0.0), "open loop")):
            rep = replay(best, stabiliser=gains)
            print(
                f"  {s} {best.nu:g} {name:<16}: travel error at T {rep.travel_error_m * 100:5.1f}"
                f" cm, after 1 s {rep.settled_travel_error_m * 100:5.1f} cm; max speed error "
                f"{rep.max_speed_error_mps:.3f} m/s; final speed {rep.final_speed_mps:.3f} m/s"
            )


def _investigations() -> None:
    prof = load_profile("nominal")
    print("\ninvestigation 1: hip-torque bound at tau_p_ref instead of the maximum torque")
    cfg = StudyConfig(hip_torque_max_nm=prof.tau_p_ref_nm)
    study = run_study(config=cfg, jobs=2)
    for s in SCHEMES:
        print(f"  J {s}: " + " ".join(f"{r.J:.4f}" for r in study.for_scheme(s)))
    print("  trends:", trends(study))
    print("\ninvestigation 2: sensitivities beyond 1 (outside the schemes' range; symbolic only)")
    for s, nus in (("hics1", (0.8, 0.9, 1.0, 1.2, 1.4)), ("hics2", (1.0, 1.2, 1.4, 1.6, 1.8))):
        rows = solve_chain(s, nus, prof)
        cells = [
            f"{r.nu:g}: {r.J:.4f}" if r.feasible else f"{r.nu:g}: cannot {r.failed}" for r in rows
        ]
        print(f"  {s}: " + ", ".join(cells))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="timing and comparison only")
    args = ap.parse_args()
    study = _timing(args.repeat)
    _comparison(study)
    if args.quick:
        return
    _mesh()
    _cross_check(study)
    _investigations()
    assert all(math.isfinite(r.J) for r in study.results)
    assert set(PUBLISHED) == {m for m, _, _ in METRICS}


if __name__ == "__main__":
    main()
