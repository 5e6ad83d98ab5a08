"""Spin control (§5.3), the torso layer (§6.2) and the sensors (§4)."""

import math

import numpy as np
import pytest

from pure_courses.body import load_profile
from pure_courses.control import SensorConfig, SensorNoise
from pure_courses.control.sensors import Biquad
from pure_courses.loop.closed_loop import ClosedLoop, LoopConfig

from .conftest import deg, ride


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_held_twist_spins_and_upright_stops(make_loop, sign):
    loop = make_loop("hacs3")
    out = ride(loop, 10.0, twist=lambda lp: sign * deg(15.0) if 0.5 < lp.t < 6.0 else 0.0)
    t, rate = out["t"], out["psi_dot"]
    held = (t > 4.0) & (t < 6.0)
    assert np.all(np.sign(rate[held]) == sign)
    assert np.ptp(rate[held]) < 0.05 * np.abs(rate[held]).mean()  # steady
    assert np.abs(rate[held]).mean() > 0.3  # rad/s
    assert np.abs(rate[t > 9.0]).max() < 0.02  # twist back to 0 stops the spin
    assert np.abs(out["x"]).max() < 0.05  # spinning in place


def test_spin_rate_scales_with_nu_z(make_loop):
    rates = []
    for nu_z in (0.3, 0.9):
        out = ride(make_loop("hacs3", nu_z=nu_z), 5.0, twist=deg(15.0))
        rates.append(out["psi_dot"][-1])
    assert 0 < rates[0] < rates[1]


def test_lean_step_waits_for_the_reaction_delay():
    for name in ("nominal", "ab-novice"):
        prof = load_profile(name)
        loop = ClosedLoop(prof, "baseline")
        out = ride(loop, 2.0, lean_f=lambda lp: deg(10.0) if lp.t >= 0.995 else 0.0)
        t, zeta = out["t"], out["zeta_f"]
        moving = t[np.abs(zeta) > deg(0.05)]
        onset = moving[0] - 1.0
        assert prof.reaction_delay_s <= onset + 1e-9 < prof.reaction_delay_s + 0.05


def test_lean_stays_within_rom_and_torque_within_limit():
    prof = load_profile("mwcu-novice")
    loop = ClosedLoop(prof, "hacs1", sensitivities={"nu_p": 0.5})
    # Ask for far more than the body can: full forward, then full back, hard side leans.
    out = ride(
        loop,
        8.0,
        lean_f=lambda lp: deg(60.0) if lp.t < 4.0 else -deg(60.0),
        lean_l=lambda lp: deg(40.0) if lp.t < 2.0 else -deg(40.0),
    )
    fwd, back, side = (
        prof.torso.lean_forward_rad,
        prof.torso.lean_backward_rad,
        prof.torso.lean_side_rad,
    )
    assert out["zeta_f"].max() <= fwd + deg(1.0)
    assert out["zeta_f"].min() >= -back - deg(1.0)
    assert np.abs(out["zeta_l"]).max() <= side + deg(1.0)
    assert out["zeta_f"].max() > fwd - deg(1.0)  # the ROM is reached, so the check bites
    assert np.abs(out["tau_R_active_f"]).max() <= prof.torso.max_torque_nm + 1e-9
    assert np.abs(out["tau_R_f"]).max() <= prof.torso.max_torque_nm + 1e-9


def test_twist_follows_with_rate_limit_and_range():
    prof = load_profile("nominal")
    loop = ClosedLoop(prof, "baseline")
    deltas = []
    for _ in range(400):
        loop.step(0.0, 0.0, deg(90.0))  # beyond the twist range
        deltas.append(loop.torso.delta)
    d = np.array(deltas)
    rate = np.diff(d) / loop.config.dt
    assert rate.max() <= prof.torso.twist_rate_rad_s + 1e-9
    assert d.max() <= prof.torso.twist_rad + 1e-12
    assert d[-1] == pytest.approx(prof.torso.twist_rad, rel=1e-3)


def test_tes_filter_is_a_10hz_lowpass():
    f = Biquad(10.0, 0.005)
    step = [f(1.0) for _ in range(200)]
    assert step[-1] == pytest.approx(1.0, abs=1e-9)  # unit DC gain
    f.reset()
    t = np.arange(400) * 0.005
    out = np.array([f(math.sin(2 * math.pi * 10.0 * s)) for s in t])
    assert np.abs(out[200:]).max() == pytest.approx(1 / math.sqrt(2), rel=0.02)  # -3 dB at fc


def test_tare_zeroes_the_offset_measured_while_upright():
    from pure_courses.control import Sensors

    sens = Sensors(SensorConfig(), 0.005)
    zero = (0.0,) * 6
    readings = []
    for k in range(200):  # a 5 N m seat offset (e.g. how the rider sits), then +10 N m at 0.6 s
        t = k * 0.005
        sens.read(t, zero, zero, 0.0, 0.0, 0.0, 5.0 + (10.0 if t >= 0.6 else 0.0), -3.0)
        readings.append((t, sens.tau_p_f, sens.tau_p_l))
    r = np.array(readings)
    assert sens.tare_f == pytest.approx(5.0, abs=1e-3) and sens.tare_l == pytest.approx(
        -3.0, abs=1e-3
    )
    assert np.all(r[r[:, 0] < 0.5, 1:] == 0.0)  # nothing passed on while taring
    assert abs(r[np.searchsorted(r[:, 0], 0.55), 1]) < 1e-3
    assert r[-1, 1] == pytest.approx(10.0, abs=1e-3)  # later moments arrive, offset removed


def test_a_tare_shorter_than_a_step_takes_the_first_sample():
    from dataclasses import replace

    from pure_courses.control import Sensors

    sens = Sensors(replace(SensorConfig(), tare_s=5e-7), 0.005)  # a recording allowed this
    zero = (0.0,) * 6
    for k in range(3):
        sens.read(k * 0.005, zero, zero, 0.0, 0.0, 0.0, 5.0, -3.0)
    assert sens.tared and math.isfinite(sens.tare_f) and math.isfinite(sens.tare_l)
    assert math.isfinite(sens.tau_p_f) and math.isfinite(sens.tau_p_l)


def test_same_seed_same_run_and_noise_changes_with_seed():
    prof = load_profile("nominal")
    cfg = LoopConfig(sensors=SensorConfig(noise=SensorNoise.typical()))

    def run(seed):
        loop = ClosedLoop(prof, "hacs3", config=cfg, seed=seed)
        out = ride(loop, 3.0, lean_f=deg(8.0))
        return np.column_stack([out["x"], out["theta_f"]])

    np.testing.assert_array_equal(run(1), run(1))
    assert np.abs(run(1) - run(2)).max() > 1e-6


def test_default_integrator_agrees_with_fine_rk4_over_the_full_rom():
    """The cheap default (one midpoint step per 5 ms) against RK4 with 4 sub-steps on a ride
    that swings the torso from one end of its range of motion to the other at full rate."""
    prof = load_profile("mwcu-novice")

    def run(cfg):
        loop = ClosedLoop(prof, "hacs1", sensitivities={"nu_p": 0.5}, config=cfg)
        out = ride(loop, 8.0, lean_f=lambda lp: deg(60.0) if lp.t < 4.0 else -deg(60.0))
        return out

    default = run(LoopConfig())
    fine = run(LoopConfig(integrator="rk4", substeps=4))
    assert default["zeta_f"].max() > prof.torso.lean_forward_rad - deg(1.0)  # the ROM is used
    assert default["zeta_f"].min() < -prof.torso.lean_backward_rad + deg(1.0)
    assert np.abs(default["x"] - fine["x"]).max() < 2e-3  # m
    assert np.degrees(np.abs(default["theta_f"] - fine["theta_f"]).max()) < 0.1
    assert np.degrees(np.abs(default["zeta_f"] - fine["zeta_f"]).max()) < 0.1
