"""Score card terms on hand-built frame sequences with known answers (SPEC §10)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from pure_courses.body import load_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Frame
from pure_courses.paths import courses_dir
from pure_courses.scoring import PENALISED, score_frames
from pure_courses.world import Event

R = 2.0 / 17.6
DT = 0.005
PROFILE = load_profile("nominal")
HALLWAY = load_course(courses_dir() / "hallway-forward.yaml")
BRAKING = load_course(courses_dir() / "braking.yaml")


def frame(k, x, y, speed, zeta=0.0, phi=0.0, tau_R=0.0, events=(), clearance=0.5, tau=0.0):
    return Frame(
        step=k, t=k * DT, x=x, y=y, psi=math.pi / 2, vx=0.0, vy=speed, speed=speed,
        speed_cmd=speed, psi_dot=0.0, plane_f=(phi, 0.0, zeta, speed / R, 0.0, 0.0),
        plane_l=(0.0,) * 6, twist=0.0, target=(0.0, 0.0, 0.0), tau_R=(tau_R, 0.0),
        tau_p=(-tau_R, 0.0), tau=(tau, 0.0, 0.0), motors=(0.0, 0.0, 0.0), f_wall=(0.0, 0.0),
        in_contact=False, clearance=clearance, indicator_red=(), projected=(), events=tuple(events),
    )  # fmt: skip


def straight_run(course, speed, seconds, events_at=None):
    """Frames moving up the hallway centreline at constant speed; events_at: {step: [Event]}."""
    x0, y0 = course.start.x, course.start.y
    n = round(seconds / DT)
    return [
        frame(k, x0, y0 + speed * k * DT, speed, events=(events_at or {}).get(k, ()))
        for k in range(n + 1)
    ]


def test_known_tape_crossing_costs_its_penalty_and_is_placed():
    ev = Event(1.0, "tape_enter", 1.5, 3.0, 0, 0.0, "hallways[0] left edge")
    gates = {
        round(2.5 / DT): [Event(2.5, "checkpoint", 1.5, 3.5, 0)],
        round(5.5 / DT): [Event(5.5, "checkpoint", 1.5, 6.5, 1)],
    }
    frames = straight_run(HALLWAY, 1.0, 8.0, {round(1.0 / DT): [ev], **gates})
    card = score_frames(frames, HALLWAY, PROFILE, R, "goal", True)
    assert [(i.kind, i.t, i.x, i.y) for i in card.infractions] == [("tape_crossing", 1.0, 1.5, 3.0)]
    assert card.terms["tape_crossing"] == pytest.approx(0.95)
    assert card.score == pytest.approx(95.0)
    assert card.metrics["path_length_m"] == pytest.approx(8.0)
    assert card.metrics["max_speed_mps"] == pytest.approx(1.0)
    assert card.metrics["route_rms_lateral_m"] == pytest.approx(0.0, abs=1e-12)
    assert card.counts()["tape_crossing"] == 1


def test_missed_gates_and_partial_route_on_timeout():
    frames = straight_run(HALLWAY, 0.5, 8.0)  # 4 m of the 8 m route, no gate events
    card = score_frames(frames, HALLWAY, PROFILE, R, "timeout", False)
    kinds = [i.kind for i in card.infractions]
    assert kinds.count("missed_checkpoint") == 2
    assert [i.detail for i in card.infractions if i.kind == "missed_checkpoint"] == [
        "gate 1",
        "gate 2",
    ]
    # 4 m reached, but the first gate (2.5 m along the route) was never passed: credit 2.5 m.
    assert card.terms["route_completion"] == pytest.approx(2.5 / 8.0, abs=1e-3)
    assert card.terms["failure_factor"] == pytest.approx(0.7)
    assert card.score == pytest.approx(100 * 2.5 / 8.0 * 0.9**2 * 0.7, rel=1e-3)
    assert not card.completed and card.status == "timeout"


def test_known_braking_distance_time_and_effort():
    v0, t_red, decel = 1.5, 1.0, 0.75  # m/s, s, m/s^2
    zeta, tau_R = 0.1, 10.0  # held torso lean [rad] and hip torque [N m] while braking
    frames, _x = [], 0.0
    y0 = BRAKING.start.y
    n = round(4.0 / DT)
    for k in range(n + 1):
        t = k * DT
        v = v0 if t < t_red else max(0.0, v0 - decel * (t - t_red))
        s = v0 * t if t < t_red else v0 * t_red + v0 * (t - t_red) - 0.5 * decel * (t - t_red) ** 2
        s = min(s, v0 * t_red + v0**2 / (2 * decel))
        events = [Event(t, "indicator_red", 2.2, y0 + s, 0, v)] if k == round(t_red / DT) else []
        frames.append(frame(k, 2.2, y0 + s, v, zeta=zeta, phi=s / R, tau_R=tau_R, events=events))
    card = score_frames(frames, BRAKING, PROFILE, R, "stopped", True)
    m = card.metrics
    t_stop_exact = t_red + (v0 - 0.05) / decel
    t_stop = math.ceil(t_stop_exact / DT - 1e-9) * DT  # first frame below 0.05 m/s
    assert m["braking_time_s"] == pytest.approx(t_stop - t_red, abs=1e-9)
    dist = v0 * (t_stop - t_red) - 0.5 * decel * (t_stop - t_red) ** 2
    assert m["braking_distance_m"] == pytest.approx(dist, abs=1e-9)
    # J = ∫ (zeta²/ROM² + (phi - phi0)²/phi_max² + tau_R²/tau_max²) dt over [t_red, t_stop].
    rom = PROFILE.lean_rom_rad
    phi_max = BRAKING.scoring.braking_lane_m / R
    tau_max = PROFILE.torso.max_torque_nm

    def integrand(tau):
        s = v0 * tau - 0.5 * decel * tau**2
        return zeta**2 / rom**2 + (s / R) ** 2 / phi_max**2 + tau_R**2 / tau_max**2

    expected, _ = quad(integrand, 0.0, t_stop - t_red)
    assert m["braking_effort"] == pytest.approx(expected, rel=1e-4)
    assert m["braking_effort_per_s"] == pytest.approx(expected / (t_stop - t_red), rel=1e-4)


def test_torso_rom_tilt_phri_and_clearance():
    frames = []
    for k in range(401):
        zeta = -0.1 + 0.3 * k / 400  # sweep from -0.1 to 0.2 rad
        frames.append(
            frame(k, 1.5, 1.0, 0.0, zeta=zeta, tau_R=-30.0 * zeta, clearance=0.4 - k / 2000)
        )
    card = score_frames(frames, HALLWAY, PROFILE, R, "request", False)
    assert card.metrics["torso_rom_deg"] == pytest.approx(math.degrees(0.3))
    assert card.metrics["max_phri_nm"] == pytest.approx(6.0)
    assert card.metrics["min_clearance_m"] == pytest.approx(0.2)
    assert not [i for i in card.infractions if i.kind == "missed_checkpoint"]  # not judged


def test_smoothness_is_the_rms_torque_rate():
    frames = [frame(k, 1.5, 1.0, 0.0, tau=2.0 * (k % 2)) for k in range(101)]  # square wave
    card = score_frames(frames, HALLWAY, PROFILE, R, "request", False)
    assert card.metrics["smoothness_nm_s"] == pytest.approx(2.0 / DT)


GATE_1 = Event(2.5, "checkpoint", 1.5, 3.5, 0)
GATE_2 = Event(5.5, "checkpoint", 1.5, 6.5, 1)


def test_route_credit_stops_at_the_first_gate_not_passed_in_order():
    both = {round(2.5 / DT): [GATE_1], round(5.5 / DT): [GATE_2]}
    frames = straight_run(HALLWAY, 1.0, 7.0, both)  # 6 m reached of the 8 m route (from y=1)
    card = score_frames(frames, HALLWAY, PROFILE, R, "fall", False)
    assert card.terms["route_completion"] == pytest.approx(7.0 / 8.0, abs=2e-3)
    # Gate 2 only: credit stops at gate 1 (2.5 m).
    only_2 = straight_run(HALLWAY, 1.0, 7.0, {round(5.5 / DT): [GATE_2]})
    card = score_frames(only_2, HALLWAY, PROFILE, R, "fall", False)
    assert card.terms["route_completion"] == pytest.approx(2.5 / 8.0, abs=1e-3)
    # Gate 2 passed before gate 1 (out of order): credit stops at gate 2 (5.5 m).
    early_2 = Event(2.0, "checkpoint", 1.5, 6.5, 1)
    late_1 = Event(3.0, "checkpoint", 1.5, 3.5, 0)
    swapped = straight_run(HALLWAY, 1.0, 7.0, {round(2.0 / DT): [early_2], round(3 / DT): [late_1]})
    card = score_frames(swapped, HALLWAY, PROFILE, R, "fall", False)
    assert card.terms["route_completion"] == pytest.approx(5.5 / 8.0, abs=1e-3)
    assert card.status == "fall" and card.terms["failure_factor"] == pytest.approx(0.5)
    assert card.score == pytest.approx(100 * 5.5 / 8.0 * 0.5, rel=1e-3)


def test_failure_penalties_come_from_the_course():
    import dataclasses

    pens = dataclasses.replace(HALLWAY.scoring.penalties, fall=0.2, timeout=0.6)
    course = dataclasses.replace(
        HALLWAY, scoring=dataclasses.replace(HALLWAY.scoring, penalties=pens)
    )
    frames = straight_run(HALLWAY, 1.0, 3.0, {round(2.5 / DT): [GATE_1]})
    fall = score_frames(frames, course, PROFILE, R, "fall", False)
    timeout = score_frames(frames, course, PROFILE, R, "timeout", False)
    assert fall.terms["failure_factor"] == pytest.approx(0.8)
    assert timeout.terms["failure_factor"] == pytest.approx(0.4)
    assert timeout.score == pytest.approx(fall.score * 0.4 / 0.8)


def test_statuses():
    moving = straight_run(HALLWAY, 1.0, 3.0)
    resting = straight_run(HALLWAY, 0.0, 3.0)
    assert score_frames(moving, HALLWAY, PROFILE, R, "goal", True).status == "completed"
    assert score_frames(moving, HALLWAY, PROFILE, R, "timeout", False).status == "timeout"
    assert score_frames(moving, HALLWAY, PROFILE, R, "max-time", False).status == "timeout"
    stopped = score_frames(resting, HALLWAY, PROFILE, R, "timeout", False)
    assert stopped.status == "stopped" and stopped.terms["failure_factor"] == pytest.approx(0.7)
    quit_ = score_frames(moving, HALLWAY, PROFILE, R, "request", False)
    assert quit_.status == "quit" and quit_.reason == "quit"
    assert quit_.terms["failure_factor"] == 1.0
    assert not [i for i in quit_.infractions if i.kind == "missed_checkpoint"]


def test_braking_not_at_rest_by_the_end_is_a_timeout():
    # Moving at 0.5 m/s when the run is reported "stopped": no stop after the red light.
    frames = straight_run(BRAKING, 0.5, 3.0)
    card = score_frames(frames, BRAKING, PROFILE, R, "stopped", True)
    assert card.status == "timeout" and not card.completed
    assert card.terms["failure_factor"] == pytest.approx(0.7)
    assert card.score < 70.0
    rest = score_frames(straight_run(BRAKING, 0.0, 3.0), BRAKING, PROFILE, R, "stopped", True)
    assert rest.status == "completed" and rest.terms["failure_factor"] == 1.0


@settings(max_examples=60, deadline=None)
@given(
    speed=st.floats(0.0, 1.6),
    seconds=st.floats(0.5, 8.0),
    n_tape=st.integers(0, 3),
    n_wall=st.integers(0, 3),
    gates=st.sets(st.integers(0, 1)),
    reason=st.sampled_from(["fall", "timeout", "max-time", "request"]),
)
@pytest.mark.slow
def test_no_failed_run_scores_above_the_same_run_completed(
    speed, seconds, n_tape, n_wall, gates, reason
):
    n = round(seconds / DT)
    events = {}
    for j in range(n_tape):
        events.setdefault(1 + j, []).append(Event(j * DT, "tape_enter", 1.5, 1.0, 0))
    for j in range(n_wall):
        events.setdefault(1 + j, []).append(Event(j * DT, "wall_contact", 1.5, 1.0, 0, 0.3))
    for g in gates:
        events.setdefault(min(n, 10 + g), []).append(Event(0.05 + g * DT, "checkpoint", 0, 0, g))
    frames = straight_run(HALLWAY, speed, seconds, events)
    done = score_frames(frames, HALLWAY, PROFILE, R, "goal", True)
    failed = score_frames(frames, HALLWAY, PROFILE, R, reason, False)
    same = [i.kind for i in failed.infractions if i.kind in PENALISED]
    if reason != "request":  # a quit run is not judged on its gates: fewer infractions
        assert same == [i.kind for i in done.infractions if i.kind in PENALISED]
    assert failed.score <= done.score + 1e-9
    assert failed.status != "completed"


def test_json_shape():
    card = score_frames(straight_run(HALLWAY, 1.0, 1.0), HALLWAY, PROFILE, R, "request", False)
    d = card.to_dict()
    for key in ("status", "completed", "time_s", "score", "terms", "infractions", "metrics"):
        assert key in d
    assert d["status"] == "quit" and "failure_factor" in d["terms"]
    for key in ("braking_distance_m", "braking_time_s", "braking_effort", "max_tilt_deg",
                "torso_rom_deg", "max_phri_nm", "path_length_m", "min_clearance_m"):  # fmt: skip
        assert key in d["metrics"]
