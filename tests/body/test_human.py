"""The human braking model: calibration facts of the experienced pilot riders (issue 17), the
novice rules, the profile section and the cohort files."""

from __future__ import annotations

import math
import statistics

import pytest

from pure_courses.body import load_profile, parse_profile
from pure_courses.body.human import NOVICE_RULES, HumanBraking, derive_braking
from pure_courses.cohort import load_cohort
from pure_courses.errors import ConfigError
from pure_courses.paths import courses_dir
from pure_courses.runner import build_simulation, resolve_course
from pure_courses.scoring import ScoreKeeper

SEEDS = (0, 1, 2)  # three trials per condition, as in the protocol
ROOT = courses_dir().parent


def _trials(profile, scheme):
    course = resolve_course("braking")
    cards = []
    for seed in SEEDS:
        sim = build_simulation(course, profile, scheme, None, seed)
        keeper = ScoreKeeper.for_simulation(sim, {})
        sim.add_observer(keeper)
        sim.run()
        cards.append(keeper.card)
    return cards


def _mean(cards, key):
    return statistics.mean(c.metrics[key] for c in cards)


@pytest.fixture(scope="module")
def pilots():
    cohort = load_cohort(ROOT / "cohorts" / "experienced.yaml")
    ab, mw = (ind.profile() for ind in cohort.individuals)
    return {"ab": ab, "mw": mw}


@pytest.fixture(scope="module")
def hacs3(pilots):
    return {k: _trials(p, "hacs3") for k, p in pilots.items()}


def test_pilots_hacs3_braking_time_and_distance_match_the_study(hacs3):
    assert all(c.completed for cards in hacs3.values() for c in cards)
    time_s = statistics.mean(_mean(cards, "braking_time_s") for cards in hacs3.values())
    dist_m = statistics.mean(_mean(cards, "braking_distance_m") for cards in hacs3.values())
    assert abs(time_s - 1.8) <= 0.3, time_s
    assert abs(dist_m - 2.1) <= 0.35, dist_m


def test_able_bodied_pilot_brakes_on_the_light_on_hacs3(pilots):
    for seed in SEEDS:
        sim = build_simulation(resolve_course("braking"), pilots["ab"], "hacs3", None, seed)
        sim.run()
        assert sim.policy.human.cue == "light", seed


@pytest.mark.xfail(
    strict=True,
    reason="not reproduced: at the calibrated run-up the wheelchair pilot's lane check comes "
    "before red; a run-up brisk enough for red makes it slower and longer than the able-bodied "
    "pilot, against the published order (README; the tests below)",
)
def test_wheelchair_pilot_brakes_on_the_light_on_hacs3(pilots):
    for seed in SEEDS:
        sim = build_simulation(resolve_course("braking"), pilots["mw"], "hacs3", None, seed)
        sim.run()
        assert sim.policy.human.cue == "light", seed


def test_wheelchair_pilot_brakes_shorter_and_quicker(hacs3):
    ab, mw = hacs3["ab"], hacs3["mw"]
    assert _mean(mw, "braking_distance_m") < _mean(ab, "braking_distance_m")
    assert _mean(mw, "braking_time_s") < _mean(ab, "braking_time_s")
    # ... while the able-bodied rider uses more lean and a larger interaction moment
    assert _mean(ab, "torso_rom_deg") > _mean(mw, "torso_rom_deg")
    assert _mean(ab, "max_phri_nm") > _mean(mw, "max_phri_nm")


def _ride(profile, scheme, seed, **options):
    """One braking trial: the score card, the rider's braking state machine (None for the
    idealised rider) and the largest forward lean [rad] of the run."""
    sim = build_simulation(
        resolve_course("braking"), profile, scheme, None, seed, "scripted", options
    )
    keeper = ScoreKeeper.for_simulation(sim, {})
    sim.add_observer(keeper)
    sim.run()
    return keeper.card, sim.policy.human, keeper.lean[1]


def test_body_limit_wheelchair_pilot_stops_slower_and_longer_from_red_on_hacs3(pilots):
    # Why braking on red and "the wheelchair user shorter and quicker" do not fit together: the
    # idealised rider (no reaction time, full backward range at the full lean rate from red)
    # is the body's limit, and the wheelchair pilot's is slower and longer than the
    # able-bodied pilot's (smaller backward range, less torque, slower lean, later torso).
    ab = _ride(pilots["ab"], "hacs3", 0, braking="ideal")[0].metrics
    mw = _ride(pilots["mw"], "hacs3", 0, braking="ideal")[0].metrics
    assert mw["braking_time_s"] > ab["braking_time_s"] + 0.2
    assert mw["braking_distance_m"] > ab["braking_distance_m"]


def test_run_up_brisk_enough_for_red_makes_the_wheelchair_pilot_slower(pilots):
    # The other side of the trade: with a brisker self-selected run-up (acceleration 0.8 m/s^2,
    # easing onto the speed loop at 0.8 x the threshold) both pilots brake on red and stay in
    # the lane, but the wheelchair pilot is then the slower and longer one.
    brisk = {"accel_mps2": 0.8, "accel_ease_at": 0.8, "accel_ease_hold": 0.0}
    cards = {}
    for who, profile in pilots.items():
        d = profile.to_dict()
        d["human"] = {**d.get("human", {}), **brisk}
        cards[who] = []
        for seed in SEEDS:
            card, human, _ = _ride(parse_profile(d), "hacs3", seed)
            assert human.cue == "light", (who, seed)
            assert "tape_crossing" not in [i.kind for i in card.infractions], (who, seed)
            cards[who].append(card)
    for key in ("braking_time_s", "braking_distance_m"):
        assert _mean(cards["mw"], key) > _mean(cards["ab"], key), key


def test_wheelchair_pilot_stops_on_hacs3_begin_before_red(pilots):
    # ... so today's "shorter and quicker" is counted from a red that came during the stop:
    # measured from where the stop began, the wheelchair pilot needs more than is scored.
    for seed in SEEDS:
        sim = build_simulation(resolve_course("braking"), pilots["mw"], "hacs3", None, seed)
        keeper = ScoreKeeper.for_simulation(sim, {})
        sim.add_observer(keeper)
        sim.run()
        human = sim.policy.human
        assert human.cue == "lane" and human.t_brake < keeper.red_t, seed
        assert sim.t - human.t_brake > keeper.card.metrics["braking_time_s"] + 0.2, seed


@pytest.mark.parametrize("name", ["experienced", "novice-abi", "novice-mwcu"])
def test_pilots_and_novices_stop_inside_the_lane_on_hacs3(name):
    # The published riders all stopped inside the taped lane: no tape crossing, every trial.
    for ind in load_cohort(ROOT / "cohorts" / f"{name}.yaml").individuals:
        for card in _trials(ind.profile(), "hacs3"):
            assert card.completed, (ind.id, card.reason)
            kinds = [i.kind for i in card.infractions]
            assert "tape_crossing" not in kinds, (ind.id, card.infractions)


SCHEMES = ("hics1", "hics2", "hacs1", "hacs2", "hacs3")


@pytest.fixture(scope="module")
def five(pilots):
    return {k: {s: _trials(p, s) for s in SCHEMES} for k, p in pilots.items()}


@pytest.mark.slow
def test_both_pilots_complete_braking_with_all_five_schemes(five):
    for cards in five.values():
        assert all(c.completed for cs in cards.values() for c in cs)


@pytest.mark.xfail(
    strict=True,
    reason="not reproduced: the wheelchair pilot crosses with HICS-2 and HACS-2: its stop, "
    "begun on its scheme-blind lane check, at the body's limit, needs more lane than is left "
    "(README; test_wheelchair_pilots_slow_scheme_stops_need_more_lane_than_left)",
)
@pytest.mark.slow
def test_both_pilots_stop_inside_the_lane_with_all_five_schemes(five):
    for cards in five.values():
        assert all(not c.infractions for cs in cards.values() for c in cs)


@pytest.mark.parametrize("scheme", ["hics2", "hacs2"])
def test_wheelchair_pilots_slow_scheme_stops_need_more_lane_than_left(pilots, scheme):
    # Why the wheelchair pilot crosses with HICS-2 and HACS-2: the stop begins on its lane
    # check (before red) and is at the body's limit from there on, yet rolls further than the
    # lane that was left when it began.
    course = resolve_course("braking")
    for seed in SEEDS:
        sim = build_simulation(course, pilots["mw"], scheme, None, seed)
        track = []
        sim.add_observer(_Positions(track))
        sim.run()
        human = sim.policy.human
        assert human.cue == "lane", seed
        y0 = next(y for t, y in track if t >= human.t_brake)
        lane_end = max(pt[1] for pt in course.tape[0]) - course.footprint_m  # footprint meets tape
        left = lane_end - y0
        assert track[-1][1] - y0 > left, seed


class _Positions:
    def __init__(self, out):
        self.out = out

    def on_start(self, sim):
        pass

    def on_frame(self, f):
        self.out.append((f.t, f.y))


@pytest.mark.parametrize("who", ["ab", "mw"])
def test_effort_hacs1_lowest_hacs3_second_hacs2_above_both(five, who):
    effort = {s: _mean(five[who][s], "braking_effort") for s in SCHEMES}
    ranked = sorted(effort, key=effort.get)
    assert ranked[:2] == ["hacs1", "hacs3"], effort
    assert effort["hacs2"] > max(effort["hacs1"], effort["hacs3"])


@pytest.mark.parametrize("who", ["ab", "mw"])
@pytest.mark.parametrize("key", ["torso_rom_deg", "max_phri_nm"])
def test_rom_and_moment_hacs1_and_hacs3_below_hacs2(five, who, key):
    m = {s: _mean(five[who][s], key) for s in SCHEMES}
    assert max(m["hacs1"], m["hacs3"]) < m["hacs2"], m


def test_hacs1_at_the_wheelchair_pilots_nu_p_needs_more_forward_lean(pilots):
    # Why HACS-1's ROM is not the lowest for the wheelchair pilot: at its nu_P (0.6) HACS-1
    # commands at most phi_dot_max nu_P = 1.2 m/s, so the light is reached only with the lean's
    # own push through the balance loop, nearly the whole forward range (HACS-3's integral
    # gets there with less).
    assert pilots["mw"].sensitivities.nu_p * 2.0 < 1.4  # 17.6 rad/s is 2 m/s
    fwd = {s: _ride(pilots["mw"], s, 0)[2] for s in ("hacs1", "hacs3")}
    assert math.degrees(fwd["hacs1"] - fwd["hacs3"]) > 2.0, fwd
    assert fwd["hacs1"] > 0.9 * pilots["mw"].sagittal_range_rad[1], fwd


@pytest.mark.xfail(
    strict=True,
    reason="not reproduced: at the profile's nu_P HACS-1 needs more forward lean, and its "
    "stop's lean-back moment, than HACS-3 (README; the test above)",
)
def test_rom_and_moment_hacs1_lowest_of_all_five(five):
    for cards in five.values():
        for key in ("torso_rom_deg", "max_phri_nm"):
            m = {s: _mean(cards[s], key) for s in SCHEMES}
            assert min(m, key=m.get) == "hacs1", (key, m)


def test_novice_values_follow_the_stated_rules_not_a_fit():
    exp = derive_braking("able_bodied", "experienced")
    nov = derive_braking("able_bodied", "novice")
    assert exp == HumanBraking()
    for key, factor in NOVICE_RULES.items():
        assert getattr(nov, key) == pytest.approx(getattr(exp, key) * factor)
    assert nov.light_reaction_s > exp.light_reaction_s and nov.brake_effort < exp.brake_effort


def test_reaction_time_varies_from_trial_to_trial_with_the_seed(pilots):
    from random import Random

    from pure_courses.body.human import BrakingRider, braking_for_profile

    p = pilots["ab"]
    draws = [BrakingRider(braking_for_profile(p), p, Random(s), 1.4).reaction_s for s in range(40)]
    assert len(set(draws)) == 40
    assert statistics.mean(draws) == pytest.approx(HumanBraking().light_reaction_s + 0.0, abs=0.02)
    assert 0.02 < statistics.stdev(draws) < 0.06
    again = BrakingRider(braking_for_profile(p), p, Random(3), 1.4).reaction_s
    assert again == draws[3]


def test_profile_human_section_round_trips_and_refuses_faults():
    d = load_profile("nominal").to_dict()
    d["human"] = {"brake_effort": 0.6, "tuned": {"hacs3": {"nu_p": 0.4, "nu_i": 0.05}}}
    p = parse_profile(d)
    assert parse_profile(p.to_dict()) == p
    assert p.human.tuned_for("HACS3") == {"nu_p": 0.4, "nu_i": 0.05}
    for bad, where in (
        ({"brake_efort": 0.6}, "human.brake_efort: unknown key; did you mean 'brake_effort'?"),
        ({"brake_effort": 2}, "human.brake_effort: must be between 0.05 and 1, got 2"),
        ({"tuned": {"hacs3": {"nu_x": 0.1}}}, "human.tuned.hacs3.nu_x: unknown"),
    ):
        d["human"] = bad
        with pytest.raises(ConfigError, match=where.replace("[", r"\[").replace("?", r"\?")):
            parse_profile(d, source="r.yaml")


def test_tuned_sensitivities_are_used_by_runs_unless_overridden():
    d = load_profile("nominal").to_dict()
    d["human"] = {"tuned": {"hacs3": {"nu_p": 0.33}}}
    p = parse_profile(d)
    course = resolve_course("hallway-forward")
    assert build_simulation(course, p, "hacs3").loop.sensitivities()["nu_p"] == 0.33
    assert build_simulation(course, p, "hacs1").loop.sensitivities()["nu_p"] == 0.6
    assert build_simulation(course, p, "hacs3", {"nu_p": 0.5}).loop.sensitivities()["nu_p"] == 0.5


@pytest.mark.parametrize("name", ["novice-abi", "novice-mwcu", "experienced"])
def test_shipped_cohorts_inside_the_published_ranges(name):
    cohort = load_cohort(ROOT / "cohorts" / f"{name}.yaml")
    if name.startswith("novice"):
        assert len(cohort.individuals) == 6
        assert sorted(i.sex for i in cohort.individuals) == ["female"] * 3 + ["male"] * 3
        for ind in cohort.individuals:
            assert 50 <= ind.mass_kg <= 79 and 1.60 <= ind.height_m <= 1.78
            assert ind.experience == "novice"
    for ind in cohort.individuals:
        prof = ind.profile()
        assert prof.mass_kg == ind.mass_kg and prof.max_torque_nm == ind.torso_strength_nm
        assert prof.lean_rom_rad == pytest.approx(ind.torso_rom_deg * 3.141592653589793 / 180)


def test_cohort_loader_one_line_errors(tmp_path):
    good = (ROOT / "cohorts" / "experienced.yaml").read_text()
    cases = [
        (
            good.replace("mass_kg: 63", "mass_kg: 300"),
            r"individuals\[1\]\.mass_kg: must be between 30 and 200 kg, got 300 \(line \d+\)",
        ),
        (
            good.replace("sex: male, age_y: 47", "sex: mal, age_y: 47"),
            r"individuals\[1\]\.sex: unknown value 'mal'; did you mean 'male'\?",
        ),
        (good.replace("seed: 2}", "seed: 2, rom: 3}"), r"individuals\[1\]\.rom: unknown key"),
        (good.replace("pilot-mwcu", "pilot-ab"), r"individuals\[1\]\.id: duplicate id"),
        ("name: x\nindividuals: []\n", r"individuals: .*at least 1"),
    ]
    for text, pattern in cases:
        f = tmp_path / "c.yaml"
        f.write_text(text)
        with pytest.raises(ConfigError, match=pattern) as info:
            load_cohort(f)
        assert "\n" not in str(info.value) and str(info.value).startswith(str(f))


def test_lane_check_uses_the_riders_own_stopping_estimate(pilots):
    # The wheelchair pilot's stop begins on its lane check: a rider who counts on a slower
    # device (longer lag) begins it earlier and ends further from the lane's end.
    course = resolve_course("braking")

    def ride(profile):
        sim = build_simulation(course, profile, "hacs3", None, 0)
        sim.run()
        human = sim.policy.human
        return human.cue, human.t_brake, sim.policy.route.length - sim.policy.s

    d = pilots["mw"].to_dict()
    d["human"] = {"device_lag_s": 1.2}
    cue, t_default, left_default = ride(pilots["mw"])
    cue_slow, t_slow, left_slow = ride(parse_profile(d))
    assert cue == cue_slow == "lane"
    assert t_slow < t_default and left_slow > left_default + 0.1
    assert left_default > 0.0  # ... and the default stops before the route's end
