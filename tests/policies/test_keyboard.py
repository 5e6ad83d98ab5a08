"""The keyboard proxy rider (SPEC §6.3): key mapping, ramping, release, scripts, pygame events."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pure_courses.body import load_profile
from pure_courses.course import parse_course
from pure_courses.errors import ConfigError, PureCoursesError
from pure_courses.policies import make_policy
from pure_courses.policies.keyboard import (
    KEY_LEAN_FRACTION,
    KEY_TWIST_FRACTION,
    KeyboardPolicy,
    KeyEvent,
    load_key_script,
    parse_key_script,
)

from ._runs import ride

NOMINAL = load_profile("nominal")
HOLD_S = (0.5, 2.5)  # key held from, to [s]
RIDE_S = 5.0


def open_floor():
    """A 12 m x 12 m walled room with nothing in it; start in the middle facing north."""
    return parse_course(
        {
            "name": "open-floor",
            "arena": {"min": [0, 0], "max": [12, 12]},
            "start": {"x": 6.0, "y": 6.0, "heading_deg": 90},
            "time_limit_s": 30,
            "walls": [[[0, 0], [12, 0], [12, 12], [0, 12], [0, 0]]],
            "route": [[6.0, 6.0], [6.0, 10.0]],
            "goal": {"center": [1.0, 11.0], "radius": 0.3},
        }
    )


FLOOR = open_floor()


def hold(key: str) -> list[dict]:
    return [{"t": HOLD_S[0], "down": key}, {"t": HOLD_S[1], "up": key}]


@pytest.fixture(scope="module")
def rides():
    keys = ("w", "s", "a", "d", "q", "e", "up", "left")
    return {k: ride(FLOOR, KeyboardPolicy(hold(k)), NOMINAL, max_time=RIDE_S) for k in keys}


def moved(tr) -> tuple[float, float]:
    return tr["x"][-1] - tr["x"][0], tr["y"][-1] - tr["y"][0]


def test_holding_w_for_two_seconds_moves_forward(rides):
    tr = rides["w"]
    dx, dy = moved(tr)
    assert dy > 0.5  # heading north: forward is +y
    assert abs(dx) < 0.02
    assert rides["up"]["y"][-1] == tr["y"][-1]  # the arrow key is the same key
    assert tr.result.reason == "request" and tr.infractions() == []


def test_holding_s_moves_back(rides):
    _, dy = moved(rides["s"])
    assert dy < -0.3


@pytest.mark.parametrize(("key", "sign"), [("a", -1.0), ("d", 1.0), ("left", -1.0)])
def test_a_and_d_move_sideways(rides, key, sign):
    dx, dy = moved(rides[key])
    assert sign * dx > 0.3  # facing north, left is west (-x)
    assert abs(dy) < 0.05


@pytest.mark.parametrize(("key", "sign"), [("q", 1.0), ("e", -1.0)])
def test_q_and_e_spin(rides, key, sign):
    tr = rides[key]
    assert sign * (tr["psi"][-1] - tr["psi"][0]) > 0.5  # Q counter-clockwise (+psi)
    assert np.hypot(*moved(tr)) < 0.05  # spins on the spot
    twist_goal = KEY_TWIST_FRACTION * NOMINAL.torso.twist_rad
    assert (sign * tr["target_twist"]).max() == pytest.approx(twist_goal)
    assert (sign * tr["target_twist"]).min() == 0.0  # never the other way
    # Released: the twist returns to zero and the spin stops.
    late = tr["t"] > HOLD_S[1] + 1.5
    assert np.abs(tr["twist"][late]).max() < math.radians(0.5)
    assert np.abs(np.diff(tr["psi"][late])).max() < 1e-4


def test_held_key_ramps_at_the_lean_rate_and_release_returns_upright(rides):
    tr = rides["w"]
    t, target = tr["t"], tr["target_f"]
    goal = KEY_LEAN_FRACTION * NOMINAL.torso.lean_forward_rad
    rate = NOMINAL.torso.max_lean_rate_rad_s
    assert target.max() == pytest.approx(goal)
    slope = np.abs(np.diff(target)) / np.diff(t)
    assert slope.max() <= rate * 2.0 * (1 + 1e-9)  # decisions at 100 Hz, frames at 200 Hz
    i_full = np.argmax(target >= goal)
    assert t[i_full] - HOLD_S[0] == pytest.approx(goal / rate, abs=0.015)
    # Released: the target ramps back to zero and the torso follows, upright again.
    after = t > HOLD_S[1] + goal / rate + 0.02
    assert np.all(target[after] == 0.0)
    assert np.abs(tr["zeta_f"][t > HOLD_S[1] + 1.5]).max() < math.radians(0.5)
    assert tr["zeta_f"].max() == pytest.approx(goal, abs=math.radians(1.0))


def test_opposite_keys_cancel():
    kb = KeyboardPolicy([{"t": 0.0, "down": "w"}, {"t": 0.0, "down": "s"}])
    tr = ride(FLOOR, kb, NOMINAL, max_time=1.5)
    assert np.all(tr["target_f"] == 0.0)
    assert kb.held == {"w", "s"}


def test_key_api_for_a_front_end():
    kb = make_policy("keyboard")
    assert isinstance(kb, KeyboardPolicy)
    kb.key_down("W")
    kb.key_down("q")
    assert kb.held == {"w", "q"}
    kb.key_up("w")
    assert kb.held == {"q"}
    with pytest.raises(PureCoursesError, match="valid: w, up, s"):
        kb.key_down("x")
    kb.release_all()
    assert kb.held == set()


def test_pygame_events_feed_the_held_set():
    pygame = pytest.importorskip("pygame")
    pygame.display.init()
    try:
        kb = KeyboardPolicy()
        down = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP)
        assert kb.handle_event(down) is True
        assert kb.held == {"up"}
        assert kb.handle_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_e))
        assert kb.held == {"up", "e"}
        assert kb.handle_event(pygame.event.Event(pygame.KEYUP, key=pygame.K_UP))
        assert kb.held == {"e"}
        assert kb.handle_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_SPACE)) is False
        assert kb.handle_event(pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1)) is False
        assert kb.held == {"e"}
    finally:
        pygame.display.quit()


def test_key_script_from_yaml_and_json_files(tmp_path):
    script = hold("d")
    (tmp_path / "keys.yaml").write_text(
        "# SPEC §6.3 format\n[{t: 0.5, down: d}, {t: 2.5, up: d}]\n", encoding="utf-8"
    )
    (tmp_path / "keys.json").write_text(json.dumps(script), encoding="utf-8")
    expected = [KeyEvent(0.5, "down", "d"), KeyEvent(2.5, "up", "d")]
    assert load_key_script(tmp_path / "keys.yaml") == expected
    assert load_key_script(tmp_path / "keys.json") == expected
    from_file = ride(FLOOR, KeyboardPolicy(tmp_path / "keys.yaml"), NOMINAL, max_time=RIDE_S)
    from_list = ride(FLOOR, KeyboardPolicy(script), NOMINAL, max_time=RIDE_S)
    np.testing.assert_array_equal(from_file["x"], from_list["x"])


def test_restart_rewinds_the_key_script():
    from pure_courses.loop.sim import Simulation

    sim = Simulation(FLOOR, NOMINAL, KeyboardPolicy(hold("w")))
    first = sim.run(max_time=3.0)
    sim.reset()
    second = sim.run(max_time=3.0)
    assert (first.x, first.y) == (second.x, second.y)


@pytest.mark.parametrize(
    ("text", "key", "message"),
    [
        ("{t: 1, down: w}", "", "expected a list"),
        ("[{t: 1, down: x}]", "[0].down", "unknown value 'x'; valid values: w, up"),
        ("[{down: w}]", "[0].t", "missing required key: simulated time of the event, s (line 1)"),
        ("[{t: -1, down: w}]", "[0].t", "must be between 0 and 3600 s, got -1 (line 1)"),
        (
            "[{t: soon, down: w}]",
            "[0].t",
            "expected a number (s, between 0 and 3600), got string 'soon'",
        ),
        ("[{t: 1, down: w, up: w}]", "[0]", "exactly one of 'down' or 'up'"),
        ("[{t: 1}]", "[0]", "exactly one of 'down' or 'up'"),
        ("[{t: 1, press: w}]", "[0].press", "unknown key; valid keys here: t, down, up"),
        ("[3]", "[0]", "expected a mapping {t: seconds, down|up: key}, got number 3 (line 1)"),
        (
            "[{t: 1, down: w}",
            "",
            "YAML syntax error: expected ',' or ']', but got '<stream end>' (line 1)",
        ),
    ],
)
def test_malformed_key_scripts_give_one_line_errors(tmp_path, text, key, message):
    path = tmp_path / "keys.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_key_script(path)
    err = info.value
    assert err.file == str(path)
    assert err.key == key
    assert message in err.message
    assert "\n" not in str(err)


def test_missing_and_bad_json_key_scripts(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_key_script(tmp_path / "nope.yaml")
    bad = tmp_path / "keys.json"
    bad.write_text("[{'t': 1}]", encoding="utf-8")
    with pytest.raises(
        ConfigError,
        match=r"invalid JSON: Expecting property name enclosed in double quotes \(line 1\)",
    ):
        load_key_script(bad)
    with pytest.raises(ConfigError, match=r"<key script>: \[0\]\.down"):
        parse_key_script([{"t": 0, "down": 5}])


def test_a_key_script_may_press_c_the_practice_scheme_key_and_nothing_else_new(tmp_path):
    path = tmp_path / "keys.yaml"
    path.write_text("[{t: 0.5, down: C}, {t: 0.6, up: c}, {t: 0.7, down: w}]\n", encoding="utf-8")
    events = load_key_script(path)
    assert [(e.t, e.action, e.key) for e in events] == [
        (0.5, "down", "c"),
        (0.6, "up", "c"),
        (0.7, "down", "w"),
    ]
    kb = KeyboardPolicy(events)
    kb.reset(None, NOMINAL, None)
    kb._run_script(1.0)
    assert kb.held == {"w"}, "c is not a riding key: it leans nothing"
    assert kb.session_keys == ["c"], "its press waits for the practice session"
    kb.reset(None, NOMINAL, None)
    assert kb.session_keys == []
    for junk in ("cc", "tab", "shift+c", "1"):
        path.write_text(f"[{{t: 1, down: '{junk}'}}]\n", encoding="utf-8")
        with pytest.raises(ConfigError) as info:
            load_key_script(path)
        assert info.value.key == "[0].down"
        assert "valid values: w, up, s, down, a, left, d, right, q, e, c" in info.value.message
