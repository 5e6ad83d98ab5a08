"""Practice mode (SPEC.md §13): the headless loop, live sensitivities, restart."""

from __future__ import annotations

import json
import math

import pygame
import pytest

from pure_courses.view.practice import SENSITIVITY_STEP, PracticeSession


def ride(sim, helpers, max_seconds, **kw):
    frames = helpers.Frames()
    sim.add_observer(frames)
    session = PracticeSession(sim, headless=True, max_seconds=max_seconds, **kw)
    card = session.run()
    return session, card, frames.frames


def at(frames, t):
    return min(frames, key=lambda f: abs(f.t - t))


def test_w_then_release_moves_forward_and_the_card_reports_the_distance(
    make_sim, helpers, pygame_display, tmp_path, capsys
):
    sim = make_sim("hallway-forward", [{"t": 0.5, "down": "w"}, {"t": 2.5, "up": "w"}])
    out = tmp_path / "card.json"
    _, card, frames = ride(sim, helpers, 6.0, json_out=out)
    ahead = helpers.forward_distance(sim, frames)
    assert ahead > 1.0, "holding W must roll the device forward"
    sideways = abs(frames[-1].x - sim.course.start.x)
    assert sideways < 0.1 * ahead
    # Released: the torso returns upright.
    assert abs(frames[-1].plane_f[2]) < math.radians(1.0)
    assert max(f.plane_f[2] for f in frames) > math.radians(5.0)
    assert card.metrics["path_length_m"] == pytest.approx(ahead, rel=0.05)
    assert card.reason == "max-time" and card.status == "timeout"
    assert card.time_s == pytest.approx(6.0, abs=0.01)
    saved = json.loads(out.read_text())
    assert saved["metrics"]["path_length_m"] == pytest.approx(card.metrics["path_length_m"])
    printed = capsys.readouterr().out
    assert "path_length_m" in printed and f"{card.metrics['path_length_m']:.3f}" in printed


def test_s_at_speed_brakes(make_sim, helpers, pygame_display):
    coast = [{"t": 0.5, "down": "w"}, {"t": 3.0, "up": "w"}]
    brake = [*coast, {"t": 3.0, "down": "s"}, {"t": 5.0, "up": "s"}]
    _, _, free = ride(make_sim("hallway-forward", coast), helpers, 5.5)
    _, _, braked = ride(make_sim("hallway-forward", brake), helpers, 5.5)
    v0 = at(braked, 3.0).speed
    assert v0 > 0.4, "the rider must be at speed when braking"
    assert at(free, 3.0).speed == pytest.approx(v0)  # same ride until S
    # Leaning back brakes: slower than coasting, and slowing down.
    assert at(braked, 4.5).speed < 0.5 * at(free, 4.5).speed
    assert at(braked, 4.5).speed < 0.5 * v0
    assert at(braked, 4.0).plane_f[2] < -math.radians(3.0)


def _key(key, down=True, mod=0):
    kind = pygame.KEYDOWN if down else pygame.KEYUP
    return pygame.event.Event(kind, key=key, mod=mod, unicode="", scancode=0)


def test_injected_plus_minus_change_the_scheme_on_the_next_frame(make_sim, helpers, pygame_display):
    hold_w = [{"t": 0.5, "down": "w"}]
    sims = [make_sim("hallway-forward", hold_w) for _ in range(2)]
    sessions = [PracticeSession(s, headless=True) for s in sims]
    observers = [helpers.Frames() for _ in sims]
    for sim, session, obs in zip(sims, sessions, observers, strict=True):
        sim.add_observer(obs)
        session.open()
        while sim.t < 2.0:
            session.tick()
    changed, same = sims
    assert sessions[0].selected_name == "nu_p"
    nu_p = changed.loop.sensitivities()["nu_p"]
    n0 = [len(obs.frames) for obs in observers]
    pygame.event.post(_key(pygame.K_EQUALS))  # the + key (unshifted)
    sessions[0].tick()
    pygame.event.clear()
    sessions[1].tick()
    assert changed.loop.sensitivities()["nu_p"] == pytest.approx(nu_p + SENSITIVITY_STEP)
    assert changed.loop.plane_l.scheme.nu_p == pytest.approx(nu_p + SENSITIVITY_STEP)
    assert same.loop.sensitivities()["nu_p"] == pytest.approx(nu_p)
    # The very next frame commands more speed for the same lean.
    first_f, first_s = (obs.frames[n] for obs, n in zip(observers, n0, strict=True))
    assert first_f.t == pytest.approx(first_s.t)
    assert first_f.speed_cmd > first_s.speed_cmd + 1e-3
    assert sessions[0].hud().sensitivities["nu_p"] == pytest.approx(nu_p + SENSITIVITY_STEP)
    # Tab moves the selection to nu_i; - lowers it; values stay within [0, 1].
    nu_i = changed.loop.sensitivities()["nu_i"]
    pygame.event.post(_key(pygame.K_TAB))
    pygame.event.post(_key(pygame.K_MINUS))
    sessions[0].tick()
    assert sessions[0].selected_name == "nu_i"
    assert changed.loop.sensitivities()["nu_i"] == pytest.approx(max(0.0, nu_i - SENSITIVITY_STEP))
    for _ in range(30):
        pygame.event.post(_key(pygame.K_MINUS))
    sessions[0].tick()
    assert changed.loop.sensitivities()["nu_i"] == 0.0
    pygame.event.post(_key(pygame.K_TAB, mod=pygame.KMOD_LSHIFT))  # Shift+Tab goes back
    sessions[0].tick()
    assert sessions[0].selected_name == "nu_p"


def test_restart_resets_time_pose_and_infractions(make_sim, helpers, pygame_display):
    # Lean right across the hallway's tape: an infraction.
    sim = make_sim("hallway-forward", [{"t": 0.5, "down": "d"}])
    session = PracticeSession(sim, headless=True)
    session.open()
    while sim.t < 4.0 and not session.renderer.infractions["tape"]:
        session.tick()
    assert session.renderer.infractions["tape"] >= 1
    assert any(e.kind == "tape_enter" for e in sim.events)
    start = sim.course.start
    assert math.dist((sim.loop.pos_x, sim.loop.pos_y), (start.x, start.y)) > 0.2
    nu_p = sim.loop.sensitivities()["nu_p"]
    pygame.event.post(_key(pygame.K_EQUALS))
    pygame.event.post(_key(pygame.K_r))
    session.tick(0.0)  # handle the keys, no time passes
    assert sim.t == 0.0 and sim.step_index == 0
    assert (sim.loop.pos_x, sim.loop.pos_y) == (start.x, start.y)
    assert sim.loop.psi == start.heading_rad
    assert all(v == 0.0 for v in (*sim.loop.x_f, *sim.loop.x_l))
    assert sim.events == [] and sim.result is None
    assert session.renderer.infractions == {"tape": 0, "wall": 0, "projected": 0}
    assert len(session.renderer.trail) == 0
    assert session.keeper.infractions == []
    # The adjusted sensitivity is kept across the restart.
    assert sim.loop.sensitivities()["nu_p"] == pytest.approx(nu_p + SENSITIVITY_STEP)
    # The key script starts over with the attempt.
    while sim.t < 1.0:
        session.tick()
    assert sim.loop.x_l[2] < 0.0, "the rider leans right again in the second attempt"


def test_quit_ends_the_run_and_prints_the_card(make_sim, helpers, pygame_display, capsys):
    sim = make_sim("hallway-forward", [{"t": 0.5, "down": "w"}])
    session = PracticeSession(sim, headless=True)
    session.open()
    while sim.t < 1.0:
        session.tick()
    nu_p = sim.loop.sensitivities()["nu_p"]
    pygame.event.post(_key(pygame.K_KP_PLUS))
    pygame.event.post(_key(pygame.K_ESCAPE))
    session.tick()
    assert session.running, "the first Esc shows the end card"
    assert session.card is not None and session.card.reason == "quit"
    assert session.card.status == "quit"
    pygame.event.post(_key(pygame.K_ESCAPE))
    session.tick()
    assert not session.running, "Esc on the end card quits"
    assert session.card.time_s == pytest.approx(sim.t) and sim.t < 1.05
    # The card names the setting the rider ended with and when it changed.
    run = session.card.run
    assert run["sensitivities"]["nu_p"] == pytest.approx(nu_p + SENSITIVITY_STEP)
    assert run["sensitivity_changes"] == [
        {"t": pytest.approx(sim.t, abs=0.01), "name": "nu_p", "value": pytest.approx(nu_p + 0.05)}
    ]
    assert "quit" in capsys.readouterr().out


def test_pause_stops_time_and_help_toggles(make_sim, pygame_display):
    sim = make_sim("hallway-forward")
    session = PracticeSession(sim, headless=True)
    session.open()
    session.tick()
    t = sim.t
    assert t > 0.0
    pygame.event.post(_key(pygame.K_p))
    for _ in range(5):
        session.tick()
    assert sim.t == t and session.hud().paused
    pygame.event.post(_key(pygame.K_p))
    pygame.event.post(_key(pygame.K_h))
    session.tick()
    assert sim.t == t and session.hud().show_help, "the help overlay stops time too"
    pygame.event.post(_key(pygame.K_h))
    session.tick()
    assert sim.t > t and not session.hud().show_help


def test_the_clock_paces_the_steps(make_sim, pygame_display):
    """Wall time in, simulated time out: 1 s of frames is 200 steps (at 60 fps)."""
    sim = make_sim("hallway-forward")
    session = PracticeSession(sim, headless=True)
    session.open()
    for _ in range(60):
        session.tick(1.0 / 60.0)
    assert sim.step_index == 200
    session.tick(1.0)  # a stall: the backlog beyond MAX_CATCH_UP_S is dropped
    assert sim.step_index == 250 and session.lagging


def test_the_end_screen_is_saved(make_sim, helpers, pygame_display, tmp_path):
    from pure_courses.view.snapshot import parse_snapshot_spec

    sim = make_sim("hallway-forward", [{"t": 0.5, "down": "w"}, {"t": 1.5, "up": "w"}])
    shots = [parse_snapshot_spec(f"t={t}:{tmp_path / name}") for t, name in
             ((0.5, "a.png"), ("end", "end.png"), (99, "never.png"))]  # fmt: skip
    session, _, _ = ride(sim, helpers, 2.0, snapshots=shots)
    assert pygame.image.load(tmp_path / "a.png").get_size() == (1280, 720)
    for name in ("end.png", "never.png"):  # the end: the card beside the map, not over it
        width, height = pygame.image.load(tmp_path / name).get_size()
        assert width > 1280 and height == 720
    assert session.hud().card_lines is not None
    assert any("distance" in line for line in session.hud().card_lines)


@pytest.mark.slow
def test_the_window_loop_runs_in_real_time(make_sim, pygame_display, capsys):
    """Not headless (a dummy-driver window): simulated time follows the wall clock, the window
    shows the device, and Esc (here from a timer) ends the ride with a score card."""
    import time

    from pure_courses.view.render import DEVICE

    sim = make_sim("hallway-forward", [{"t": 0.2, "down": "w"}])
    session = PracticeSession(sim, countdown_s=0.0)
    esc = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE, mod=0)
    session.open()
    assert session.hud().show_help, "the help shows when a window opens"
    pygame.event.post(_key(pygame.K_h))  # close the help; the clock waits for a riding key
    pygame.event.post(_key(pygame.K_UP))
    for _ in range(10):
        session.tick()
    assert sim.t > 0.0
    window, frame = pygame.display.get_surface(), session.renderer.last_frame
    assert window.get_size() == (1280, 720)
    assert tuple(window.get_at(session.renderer.camera.to_screen(frame.x, frame.y)))[:3] == DEVICE
    pygame.time.set_timer(esc, 700, 2)  # Esc: the end card; Esc again: quit
    t0, t_sim0 = time.perf_counter(), sim.t
    card = session.run()
    wall = time.perf_counter() - t0
    assert 0.6 * 0.7 < sim.t - t_sim0 <= 0.7 + 0.1
    assert wall >= 1.35 and not session.running
    assert card is not None and card.reason == "quit"
    assert "score" in capsys.readouterr().out


def test_a_recorded_ride_replays_exactly_after_a_restart(make_sim, pygame_display, tmp_path):
    """The recorder sees each attempt (on_start on restart): the file replays the last one."""
    from pure_courses.recording.record import Recorder, simulation_from_recording

    script = [{"t": 0.5, "down": "w"}, {"t": 1.5, "down": "a"}, {"t": 2.5, "up": "w"}]
    sim = make_sim("hallway-forward", script)
    path = tmp_path / "ride.json"
    recorder = Recorder(path)
    sim.add_observer(recorder)
    session = PracticeSession(sim, headless=True, max_seconds=3.0, recorder=recorder,
                              json_out=tmp_path / "card.json")  # fmt: skip
    session.open()
    while sim.t < 1.2:
        session.tick()
    first = (sim.loop.pos_x, sim.loop.pos_y)
    pygame.event.post(_key(pygame.K_r))
    session.run()
    assert session.card.time_s == pytest.approx(3.0, abs=0.01)
    # Both attempts are kept: the first (ended at the restart, quit) and the second.
    assert [c.run["attempt"] for c in session.cards] == [1, 2]
    one = json.loads((tmp_path / "card.json").read_text())
    two = json.loads((tmp_path / "card-attempt2.json").read_text())
    assert one["status"] == "quit" and one["time_s"] == pytest.approx(1.2, abs=0.02)
    assert two["reason"] == "max-time" and two["time_s"] == pytest.approx(3.0, abs=0.01)
    replay = simulation_from_recording(tmp_path / "ride-attempt2.json")
    result = replay.run(max_time=3.0)
    assert (result.x, result.y) == (sim.result.x, sim.result.y)
    assert result.steps == sim.result.steps
    from pure_courses.recording.record import load_recording

    kept = load_recording(path)  # the first attempt, replayed to where it ended
    assert math.dist((kept.result["x"], kept.result["y"]), first) < 0.01
    rec = simulation_from_recording(kept).run(max_time=kept.stop_time_s)
    assert (rec.x, rec.y) == (kept.result["x"], kept.result["y"])


def test_injected_rider_keys_reach_the_rider_and_focus_loss_releases_them(make_sim, pygame_display):
    sim = make_sim("hallway-forward")
    session = PracticeSession(sim, countdown_s=0.0)  # a (dummy-driver) window: the help shows
    session.open()
    assert session.hud().show_help
    pygame.event.post(_key(pygame.K_UP))
    session.tick()
    assert sim.policy.held == {"up"} and session.hud().held == ("up",)
    assert not session.hud().show_help, "the first riding key closes the help"
    assert sim.t == 0.0 and session.waiting, "that key closed the help; the next one starts"
    pygame.event.post(_key(pygame.K_UP, down=False))
    pygame.event.post(_key(pygame.K_UP))
    session.tick()
    while sim.t < 1.5:
        session.tick()
    assert sim.loop.x_f[2] > math.radians(5.0), "the rider leans forward"
    pygame.event.post(pygame.event.Event(pygame.WINDOWFOCUSLOST))
    session.tick()
    assert sim.policy.held == set()
    session.close()


@pytest.mark.slow
def test_the_clock_waits_for_the_count_the_help_and_the_first_key(make_sim, pygame_display):
    sim = make_sim("hallway-forward")
    session = PracticeSession(sim)  # a window: help, then 3-2-1, then the first riding key
    session.open()
    for _ in range(300):  # 5 s with the help up: neither the count nor the clock runs
        session.tick(1 / 60)
    assert sim.t == 0.0 and session.hud().countdown == "3"
    pygame.event.post(_key(pygame.K_h))
    session.tick(0.0)
    seen = []
    for _ in range(200):
        session.tick(1 / 60)
        seen.append(session.hud().countdown)
    assert seen.index("2") < seen.index("1") < seen.index(next(c for c in seen if "GO" in c))
    assert sim.t == 0.0, "the clock waits for a riding key after the count"
    pygame.event.post(_key(pygame.K_w))
    session.tick(1 / 60)
    assert sim.t > 0.0 and session.hud().countdown == ""
    t = sim.t
    pygame.event.post(_key(pygame.K_h))  # the help overlay pauses the ride
    for _ in range(30):
        session.tick(1 / 60)
    assert sim.t == t
    session.close()


def test_ctrl_c_ends_the_attempt_writes_it_and_raises(make_sim, pygame_display, tmp_path):
    sim = make_sim("hallway-forward", [{"t": 0.5, "down": "w"}])
    session = PracticeSession(sim, headless=True, json_out=tmp_path / "card.json")
    session.open()
    real_tick = session.tick

    def tick(wall_dt=None):
        real_tick(wall_dt)
        if sim.t > 1.0:
            raise KeyboardInterrupt

    session.tick = tick
    with pytest.raises(KeyboardInterrupt):
        session.run()
    card = json.loads((tmp_path / "card.json").read_text())
    assert card["status"] == "quit" and card["time_s"] == pytest.approx(sim.t)


def test_attempt_paths():
    from pure_courses.view.practice import attempt_path

    assert str(attempt_path("a/card.json", 1)) == "a/card.json"
    assert str(attempt_path("a/card.json", 2)) == "a/card-attempt2.json"
    assert str(attempt_path("ride.json.gz", 3)) == "ride-attempt3.json.gz"


def test_c_cycles_the_scheme_live_and_shift_c_goes_back(make_sim, helpers, pygame_display):
    from pure_courses.control.schemes import scheme_names
    from pure_courses.view.hud import HELP_LINES

    assert any(key.startswith("C") and "scheme" in what for key, what in HELP_LINES)
    sim = make_sim("hallway-forward", [{"t": 0.3, "down": "w"}], scheme="hacs3", nu_p=0.8)
    session = PracticeSession(sim, headless=True)
    session.open()
    while sim.t < 1.0:
        session.tick()
    order = scheme_names()
    seen = []
    for _ in order:
        pygame.event.post(_key(pygame.K_c))
        session.tick()
        seen.append(session.hud().scheme)
        assert session.hud().sensitivities == sim.loop.sensitivities()
        assert session.sensitivity_names == list(sim.loop.sensitivities())
    start = order.index("hacs3")
    assert seen == [order[(start + k) % len(order)] for k in range(1, len(order) + 1)]
    assert sim.loop.scheme_name == "hacs3" and sim.result is None
    # The rider's --nu-p survives a trip through schemes without it.
    assert sim.loop.sensitivities()["nu_p"] == pytest.approx(0.8)
    pygame.event.post(_key(pygame.K_c, mod=pygame.KMOD_LSHIFT))
    session.tick()
    assert sim.loop.scheme_name == "hacs2"
    # Two presses between the same two steps are one switch.
    pygame.event.post(_key(pygame.K_c))
    pygame.event.post(_key(pygame.K_c))
    session.tick(0.0)
    assert sim.loop.scheme_name == "baseline"
    assert [c["scheme"] for c in session.scheme_changes][-1] == "baseline"
    assert len({c["t"] for c in session.scheme_changes}) == len(session.scheme_changes)
    # A restart keeps the scheme as switched (like the sensitivities); the new attempt's card
    # has no switches of the old one.
    pygame.event.post(_key(pygame.K_r))
    session.tick(0.0)
    assert sim.loop.scheme_name == "baseline" and session.scheme_changes == []
    while sim.t < 0.5:
        session.tick()
    session.end_attempt()
    assert session.card.run["scheme"] == "baseline"
    assert "scheme_changes" not in session.card.run
    assert session.cards[0].run["scheme"] == "baseline"
    assert len(session.cards[0].run["scheme_changes"]) == len(order) + 2
