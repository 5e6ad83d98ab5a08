"""The experienced pilots on the braking test with all five schemes: what the human braking model
gives, and what the idealised rider (the body's limit) gives, for the published pilot facts.

    .venv/bin/python benchmarks/pilot_braking.py [--scan | --learn | --run-up]

Seeds 0-2 (the seeds of tests/body/test_human.py), the pilots of cohorts/experienced.yaml at
their profile sensitivities. Per pilot and scheme: what began the stop ("light" = red seen,
"lane" = the rider's own lane check), tape crossings, braking time and distance as scored (from
red), the same measured from the instant the rider began its stop, effort J, torso ROM with its
forward / backward peaks, the largest interaction moment, and the idealised rider's
(``braking="ideal"``: no reaction time, full backward range at the full lean rate) time,
distance and crossings; "lag": the device lag that would make the rider's stopping estimate
(``BrakingRider.stop_distance``, margin aside) equal the stop it made. Prints a markdown table (benchmarks/RESULTS.md, human riders).

``--scan`` instead rides HACS-3 (and HICS-2 / HACS-2 for the lane estimate) with the braking
parameters of the run-up and of the lane estimate moved off their calibrated values (the
scans behind rider_models/README.md, "What is reproduced and what is not"), one line each.
``--learn`` gives each pilot a per-scheme ``device_lag_s`` learnt from trial to trial (the next
set of three trials counts on the mean "lag" the last set showed, from 0.8 s, until it settles
within 0.02 s or six sets). ``--run-up`` holds the idealised rider at full forward lean until red
(no lane check) and stops at the body's limit from red: where the light turns red at the
earliest, and where such a stop ends (the lane ends 4.07 m from the start).
"""

from __future__ import annotations

import argparse
import itertools
import math
import statistics

from pure_courses.body import parse_profile
from pure_courses.cohort import load_cohort
from pure_courses.paths import courses_dir
from pure_courses.runner import build_simulation, resolve_course
from pure_courses.scoring import ScoreKeeper

SEEDS = (0, 1, 2)
SCHEMES = ("hacs1", "hacs3", "hics1", "hics2", "hacs2")


class _Track:
    """Where and when the rider began its stop, and where the run ended."""

    def __init__(self, sim):
        self.sim = sim
        self.start = None  # (t, y, speed) when the human model left green/react
        self.end = (0.0, 0.0)

    def on_start(self, sim) -> None:
        pass

    def on_frame(self, f) -> None:
        human = self.sim.policy.human
        if self.start is None and human is not None and human.t_brake is not None:
            self.start = (f.t, f.y, f.speed)
        self.end = (f.t, f.y)


def _run(profile, scheme, seed, options=None):
    sim = build_simulation(
        resolve_course("braking"), profile, scheme, None, seed, "scripted", options
    )
    keeper = ScoreKeeper.for_simulation(sim, {})
    track = _Track(sim)
    sim.add_observer(keeper)
    sim.add_observer(track)
    sim.run()
    m = keeper.card.metrics
    row = {
        "crossed": any(i.kind == "tape_crossing" for i in keeper.card.infractions),
        "time": m["braking_time_s"],
        "dist": m["braking_distance_m"],
        "J": m["braking_effort"],
        "rom": m["torso_rom_deg"],
        "fwd": math.degrees(keeper.lean[1]),
        "back": -math.degrees(keeper.lean[0]),
        "moment": m["max_phri_nm"],
    }
    human = sim.policy.human
    if human is not None:
        row["cue"] = human.cue
        (t0, y0, v0), (t1, y1) = track.start, track.end
        row["own_time"], row["own_dist"] = t1 - t0, y1 - y0
        # The device lag that would make the rider's stopping estimate d(v) (margin aside)
        # equal this stop: what a rider who learnt the scheme's stop would count on.
        decel = human.params.lane_decel_mps2
        row["lag"] = (y1 - y0 - v0**2 / (2.0 * decel)) / v0 - human.delay
    return row


def _mean(rows, key):
    vals = [r[key] for r in rows if r[key] is not None]
    return statistics.mean(vals) if vals else math.nan


def _with(profile, **human):
    d = profile.to_dict()
    d["human"] = {**d.get("human", {}), **human}
    return parse_profile(d)


def _scan(pilots) -> None:
    """One line per setting: cues, crossings and HACS-3 times/distances of both pilots."""
    runup = itertools.product((0.4, 0.6, 0.8), (0.8, 0.9, 0.95), (0.0, 0.5, 0.8))
    settings = [{"accel_mps2": a, "accel_ease_at": e, "accel_ease_hold": h} for a, e, h in runup]
    settings += [{"lane_margin_m": m} for m in (0.35, 0.45, 0.55, 0.6)]
    settings += [{"device_lag_s": g} for g in (0.9, 1.0, 1.1, 1.2)]
    for setting in settings:
        rows = {}
        for who, profile in pilots.items():
            p = _with(profile, **setting)
            schemes = ("hacs3", "hics2", "hacs2") if "accel_mps2" not in setting else ("hacs3",)
            for scheme in schemes:
                rows[who, scheme] = [_run(p, scheme, s) for s in SEEDS]
        ab, mw = rows["pilot-ab", "hacs3"], rows["pilot-mwcu", "hacs3"]
        light = {w: sum(r["cue"] == "light" for r in rows[w, "hacs3"]) for w in pilots}
        crossed = {f"{w}/{s}": sum(r["crossed"] for r in rs) for (w, s), rs in rows.items()}
        print(
            setting,
            f"on red ab {light['pilot-ab']}/3 mw {light['pilot-mwcu']}/3;",
            f"HACS-3 ab {_mean(ab, 'time'):.2f} s {_mean(ab, 'dist'):.2f} m,",
            f"mw {_mean(mw, 'time'):.2f} s {_mean(mw, 'dist'):.2f} m;",
            "crossed",
            {k: v for k, v in crossed.items() if v} or "none",
            flush=True,
        )


def _learn(pilots) -> None:
    """Per pilot and scheme: the learnt lags in turn and how the last set of trials went."""
    for who, profile in pilots.items():
        for scheme in SCHEMES:
            lag, seen = 0.8, []
            for _ in range(6):
                rows = [_run(_with(profile, device_lag_s=lag), scheme, s) for s in SEEDS]
                seen.append(lag)
                new = min(3.0, max(0.0, _mean(rows, "lag")))
                if abs(new - lag) < 0.02:
                    break
                lag = new
            done = sum(r["time"] is not None for r in rows)
            print(
                f"{who} {scheme}: lag {' -> '.join(f'{x:.2f}' for x in seen)} s;",
                f"completed {done}/3, crossed {sum(r['crossed'] for r in rows)}/3,",
                f"{_mean(rows, 'time'):.2f} s {_mean(rows, 'dist'):.2f} m",
                flush=True,
            )


def _run_up(pilots) -> None:
    """Per scheme and pilot: where red comes at the earliest and where the stop then ends."""
    options = {
        "braking": "ideal",
        "brake_test_firm_until": 100.0,  # full forward lean until red
        "abort_decel_mps2": 100.0,  # ... with the lane check out of the way
        "abort_margin_m": 0.0,
    }
    start_y = resolve_course("braking").start.y
    for scheme in SCHEMES:
        for who, profile in pilots.items():
            sim = build_simulation(
                resolve_course("braking"), profile, scheme, None, 0, "scripted", options
            )
            keeper = ScoreKeeper.for_simulation(sim, {})
            track = _Track(sim)
            sim.add_observer(keeper)
            sim.add_observer(track)
            sim.run()
            if keeper.red_t is None:
                print(f"{scheme} {who}: the light never turns red")
                continue
            red, end = keeper.red_xy[1] - start_y, track.end[1] - start_y
            print(f"{scheme} {who}: red {red:.2f} m in, stopped {end:.2f} m in", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--scan", action="store_true", help="the parameter scans instead")
    mode.add_argument("--learn", action="store_true", help="a per-scheme lag learnt instead")
    mode.add_argument("--run-up", action="store_true", help="the fastest run-up instead")
    args = ap.parse_args()
    cohort = load_cohort(courses_dir().parent / "cohorts" / "experienced.yaml")
    pilots = {ind.id: ind.profile() for ind in cohort.individuals}
    if args.scan or args.learn or args.run_up:
        (_scan if args.scan else _learn if args.learn else _run_up)(pilots)
        return
    print(
        "| pilot | scheme | cue | crossed | time s | distance m | from own start s / m | J "
        "| ROM deg (fwd / back) | moment N m | lag s | ideal: s / m, crossed |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for ind in cohort.individuals:
        profile = ind.profile()
        for scheme in SCHEMES:
            rows = [_run(profile, scheme, s) for s in SEEDS]
            ideal = [_run(profile, scheme, s, {"braking": "ideal"}) for s in SEEDS]
            cues = [r["cue"] for r in rows]
            cue = ", ".join(f"{c} ×{cues.count(c)}" for c in ("light", "lane") if c in cues)
            print(
                f"| {ind.id} | {scheme} | {cue} | {sum(r['crossed'] for r in rows)}/3 "
                f"| {_mean(rows, 'time'):.2f} | {_mean(rows, 'dist'):.2f} "
                f"| {_mean(rows, 'own_time'):.2f} / {_mean(rows, 'own_dist'):.2f} "
                f"| {_mean(rows, 'J'):.2f} "
                f"| {_mean(rows, 'rom'):.1f} ({_mean(rows, 'fwd'):.1f} / {_mean(rows, 'back'):.1f}) "
                f"| {_mean(rows, 'moment'):.1f} | {_mean(rows, 'lag'):.2f} "
                f"| {_mean(ideal, 'time'):.2f} / {_mean(ideal, 'dist'):.2f}, "
                f"{sum(r['crossed'] for r in ideal)}/3 |"
            )


if __name__ == "__main__":
    main()
