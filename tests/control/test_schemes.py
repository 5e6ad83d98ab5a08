"""Hands-free schemes (SPEC §5.2): registry, validation, identities, behaviour."""

import itertools
import math

import numpy as np
import pytest

from pure_courses.control import PIConfig, SchemeError, make_scheme, scheme_names
from pure_courses.loop.closed_loop import LoopConfig

from .conftest import deg, ride


def test_registry_and_validation():
    assert scheme_names() == ["baseline", "hics1", "hics2", "hacs1", "hacs2", "hacs3"]
    assert make_scheme("HACS3", nu_p=0.6, nu_i=0.1).sensitivities() == {"nu_p": 0.6, "nu_i": 0.1}
    with pytest.raises(SchemeError, match="valid: baseline"):
        make_scheme("hacs4")
    with pytest.raises(SchemeError, match=r"\[0, 1\]"):
        make_scheme("hics1", nu=1.5)
    with pytest.raises(SchemeError, match="uses: nu_p"):
        make_scheme("hacs1", nu=0.5)


def _trajectory(make_loop, scheme, seconds=6.0, **sens):
    loop = make_loop(scheme, **sens)
    out = ride(loop, seconds, lean_f=lambda lp: deg(10.0) if lp.t > 0.5 else 0.0)
    return np.column_stack([out["x"], out["v_f"], out["theta_f"], out["zeta_f"]])


def test_scheme_identities_hold_exactly(make_loop):
    base = _trajectory(make_loop, "baseline")
    np.testing.assert_array_equal(_trajectory(make_loop, "hics1", nu=1.0), base)
    np.testing.assert_array_equal(_trajectory(make_loop, "hacs1", nu_p=0.0), base)
    np.testing.assert_array_equal(
        _trajectory(make_loop, "hics1", nu=0.0), _trajectory(make_loop, "hics2", nu=0.0)
    )
    assert np.abs(base[:, 0]).max() > 0.5  # the comparison is of a real ride


def _steady(make_loop, scheme, lean_deg, seconds=14.0, **sens):
    out = ride(make_loop(scheme, **sens), seconds, lean_f=deg(lean_deg))
    last = out["t"] > seconds - 1.0
    return {k: float(np.mean(v[last])) for k, v in out.items()}, out


def test_baseline_lean_gives_steady_speed_with_chassis_tilted_back(make_loop):
    s, out = _steady(make_loop, "baseline", 10.0)
    assert s["v_f"] > 0.3
    # Steady: the speed no longer changes.
    late = out["t"] > 12.0
    assert np.ptp(out["v_f"][late]) < 0.02
    assert s["theta_f"] < -math.radians(1.0)  # tilted back, against the motion


def test_hacs1_speed_grows_with_lean_and_with_nu_p(make_loop):
    v = {
        (lean, nu): _steady(make_loop, "hacs1", lean, nu_p=nu)[0]["v_f"]
        for lean in (6.0, 10.0)
        for nu in (0.0, 0.3, 0.6)
    }
    for nu in (0.0, 0.3, 0.6):
        assert v[(10.0, nu)] > v[(6.0, nu)] > 0
    for lean in (6.0, 10.0):
        assert v[(lean, 0.0)] < v[(lean, 0.3)] < v[(lean, 0.6)]
    base = _steady(make_loop, "baseline", 10.0)[0]["v_f"]
    assert v[(10.0, 0.0)] == base


def _lean_for_speed(make_loop, scheme, target, seconds=12.0, **sens):
    """Bisect the constant forward lean [deg] whose steady speed is ``target`` [m/s]."""
    lo, hi = 0.0, 22.0
    for _ in range(9):
        mid = 0.5 * (lo + hi)
        s, _ = _steady(make_loop, scheme, mid, seconds=seconds, **sens)
        lo, hi = (mid, hi) if s["v_f"] < target else (lo, mid)
    lean = 0.5 * (lo + hi)
    return lean, _steady(make_loop, scheme, lean, seconds=seconds, **sens)[0]


@pytest.mark.slow
def test_hacs1_cruise_needs_less_effort_as_nu_p_grows(make_loop):
    c = [_lean_for_speed(make_loop, "hacs1", 1.4, nu_p=nu)[1] for nu in (0.3, 0.6, 0.9)]
    for s in c:
        assert s["v_f"] == pytest.approx(1.4, abs=0.03)
    leans = [s["zeta_f"] for s in c]
    moments = [s["tau_p_f"] for s in c]
    tilts = [-s["theta_f"] for s in c]
    assert leans[0] > leans[1] > leans[2] > 0
    assert moments[0] > moments[1] > moments[2] > 0
    assert tilts[0] > tilts[1] > tilts[2]


@pytest.mark.parametrize(
    ("scheme", "sens"), [("hacs2", {"nu_i": 0.3}), ("hacs3", {"nu_p": 0.3, "nu_i": 0.3})]
)
def test_hacs_integral_holds_speed_after_upright(make_loop, scheme, sens):
    def run(scheme, **sens):
        out = ride(
            make_loop(scheme, **sens), 12.0, lean_f=lambda lp: deg(8.0) if 0.5 < lp.t < 4.0 else 0.0
        )
        t, v = out["t"], out["v_f"]
        return out, t, v, (lambda s: v[np.searchsorted(t, s)])

    out, t, _v, at = run(scheme, **sens)
    assert at(2.0) < at(3.0) < at(4.0)  # builds while leaning
    assert at(4.0) > 0.4
    assert np.abs(out["zeta_f"][t > 6.0]).max() < deg(1.0)  # upright again
    # Upright, the integral holds the speed at its command: steady over 2 s, at r * phi_dot_c.
    assert abs(at(11.9) - at(9.9)) < 0.03 * at(9.9)
    loop_cmd = make_loop(scheme, **sens)
    ride(loop_cmd, 12.0, lean_f=lambda lp: deg(8.0) if 0.5 < lp.t < 4.0 else 0.0)
    # Within 10 %: rolling resistance needs a slight forward tilt, which the LQR pays in speed.
    assert at(11.9) == pytest.approx(loop_cmd.r * loop_cmd.plane_f.phi_dot_c, rel=0.1)
    assert at(11.9) > 0.5 * at(4.0)
    # Unlike the proportional scheme, whose speed decays once upright.
    _, _, _, at_p = run("hacs1", nu_p=0.3)
    assert at_p(11.9) < 0.2 * at_p(4.0)


def test_hics1_lower_nu_less_resistance(make_loop):
    v = {nu: _steady(make_loop, "hics1", 6.0, nu=nu)[0]["v_f"] for nu in (1.0, 0.6, 0.3)}
    assert v[1.0] < v[0.6] < v[0.3]
    # nu = 0: no speed resistance, a held lean keeps accelerating.
    out = ride(make_loop("hics1", nu=0.0), 6.0, lean_f=deg(3.0))
    t, vf = out["t"], out["v_f"]
    at = [vf[np.searchsorted(t, s)] for s in (2.0, 3.0, 4.0, 5.0)]
    assert all(b > a + 0.05 for a, b in itertools.pairwise(at))


@pytest.mark.parametrize(
    ("scheme", "sens", "efforts"),
    [
        ("hacs1", {"nu_p": 0.6}, (4.0, 8.0, 12.0)),
        # HACS3's integral keeps a command from the cruise: a light lean back (4 deg, whose
        # moment the deceleration itself mostly cancels) only slows it to ~0.5 m/s.
        ("hacs3", {"nu_p": 0.6, "nu_i": 0.1}, (8.0, 10.0, 12.0)),
    ],
)
def test_braking_from_cruise_stops_sooner_with_more_lean_back(make_loop, scheme, sens, efforts):
    distances = []
    for lean_back in efforts:
        state = {"braking": False, "lean": deg(9.0)}

        def lean(lp, state=state, lean_back=lean_back):
            v = lp.r * lp.x_f[3]
            if lp.t > 12.0:
                state["braking"] = True
            if state["braking"]:
                return -deg(lean_back) if v > 0.05 else 0.0
            # A rider holding 1.4 m/s: PI on the speed error [rad per m/s].
            state["lean"] += 0.2 * (1.4 - v) * lp.config.dt
            return min(deg(22.0), state["lean"] + 0.15 * (1.4 - v))

        out = ride(make_loop(scheme, **sens), 22.0, lean_f=lean)
        t, v, x = out["t"], out["v_f"], out["x"]
        i0 = np.searchsorted(t, 12.0)
        assert np.abs(v[(t > 11.0) & (t < 12.0)] - 1.4).max() < 0.1  # a steady cruise first
        stopped = np.nonzero((t > 12.0) & (v < 0.05))[0]
        assert stopped.size, f"{scheme} did not stop leaning back {lean_back} deg"
        distances.append(x[stopped[0]] - x[i0])
    assert distances[0] > distances[1] > distances[2] > 0


def test_frontal_lean_moves_sideways_and_mirrors(make_loop):
    left = ride(
        make_loop("hacs1", nu_p=0.6), 5.0, lean_l=lambda lp: deg(6.0) if lp.t > 0.5 else 0.0
    )
    right = ride(
        make_loop("hacs1", nu_p=0.6), 5.0, lean_l=lambda lp: -deg(6.0) if lp.t > 0.5 else 0.0
    )
    assert left["y"][-1] > 0.5  # heading 0: left is +y
    assert abs(left["x"][-1]) < 1e-9
    np.testing.assert_allclose(right["y"], -left["y"], atol=1e-12)
    np.testing.assert_allclose(right["v_l"], -left["v_l"], atol=1e-12)


def test_pi_loop_reduces_ball_rate_tracking_error(make_loop):
    errors = {}
    speeds = {}
    for on in (True, False):
        cfg = LoopConfig(pi=PIConfig(enabled=on))
        out = ride(make_loop("hacs1", config=cfg, nu_p=0.6), 10.0, lean_f=deg(8.0))
        late = out["t"] > 8.0
        errors[on] = float(np.mean(np.abs(out["e_f"][late])))
        speeds[on] = float(np.mean(out["v_f"][late]))
    frictionless = ride(
        make_loop("hacs1", config=LoopConfig(friction=False), nu_p=0.6), 10.0, lean_f=deg(8.0)
    )
    v_ideal = float(np.mean(frictionless["v_f"][frictionless["t"] > 8.0]))
    assert errors[True] < 0.05 * errors[False]
    # With the PI, friction costs less speed than without it.
    assert abs(speeds[True] - v_ideal) < 0.5 * abs(speeds[False] - v_ideal)
