"""LQR design and closed-loop stability across riders (SPEC §5.1)."""

import math

import numpy as np
import pytest

from pure_courses.body import load_profile
from pure_courses.control import PIConfig, design_balance, design_yaw, make_scheme
from pure_courses.control.balance import BalancePlane
from pure_courses.control.lqr import BalanceWeights, discretize
from pure_courses.loop.closed_loop import LoopConfig
from pure_courses.model import PlanarModel, params_for_rider

from .conftest import ride

DESIGN = design_balance()


def test_speed_pole_follows_the_ball_rate_weight():
    poles = {
        w: design_balance(weights=BalanceWeights(phi_dot_rad_s=w)).speed_pole for w in (17.6, 8, 5)
    }
    assert poles[17.6] == pytest.approx(-0.3, abs=0.07)
    assert poles[8] == pytest.approx(-0.7, abs=0.07)
    assert poles[5] == pytest.approx(-1.1, abs=0.1)
    assert DESIGN.k1 < 0 and DESIGN.k2 < 0 and DESIGN.k3 < 0  # non-minimum-phase ballbot signs


def _closed_loop_matrix(mass, height, pi_on, kp_rider=600.0, kd_rider=80.0):
    """Linear discrete closed loop of one plane: plant [phi, theta, zeta, rates], the reference
    model's prediction and the PI integral, with the rider's torso PD + gravity compensation."""
    p = params_for_rider(mass, height, friction=False)
    a, b = PlanarModel(p).linearize()
    ad, bd = discretize(a, b, DESIGN.dt)
    plane = BalancePlane(DESIGN, make_scheme("baseline"), PIConfig(enabled=pi_on))
    mgl = p.planar.m_R * p.planar.g * p.planar.l_R
    n = 8  # x(6), phi_dot_pred, integral
    # Row vectors over z = [x, pred, I] for the signals of one period.
    tau_R = np.zeros(n)
    tau_R[[1, 2, 5]] = [-mgl, -kp_rider - mgl, -kd_rider]
    tau_r = np.zeros(n)
    tau_r[[1, 4, 3]] = [-DESIGN.k1, -DESIGN.k2, -DESIGN.k3]
    e = np.zeros(n)
    e[6], e[3] = 1.0, -1.0
    i_new = np.zeros(n)
    i_new[7] = 1.0
    i_new += e * DESIGN.dt
    tau_e = (plane.kp * e + plane.ki * i_new) if pi_on else np.zeros(n)
    tau = tau_r + tau_e
    m = np.zeros((n, n))
    m[:6, :6] = ad
    m[:6, :] += np.outer(bd[:, 0], tau) + np.outer(bd[:, 1], tau_R)
    m[6, [3, 1, 4]] += [1.0, DESIGN.ad[2, 0], DESIGN.ad[2, 1]]
    m[6, :] += DESIGN.bd[2, 0] * tau_r
    m[7, :] = i_new if pi_on else 0.0
    return m


@pytest.mark.parametrize("pi_on", [True, False])
def test_closed_loop_stable_for_every_rider_on_the_grid(pi_on):
    worst = -np.inf
    for mass in np.linspace(50, 79, 5):
        for height in np.linspace(1.60, 1.78, 4):
            eig = np.linalg.eigvals(_closed_loop_matrix(mass, height, pi_on))
            # Continuous-time equivalents; phi itself is cyclic (one pole at z = 1 exactly).
            keep = (np.abs(eig - 1.0) > 1e-7) & (np.abs(eig) > 1e-12)  # z = 0: deadbeat, stable
            s = np.log(eig[keep].astype(complex)) / DESIGN.dt
            worst = max(worst, s.real.max())
    assert worst < 0.0


def test_closed_loop_matrix_predicts_the_nonlinear_loop():
    """The linear analysis above describes the implementation: same first steps from a tilt."""
    prof = load_profile("nominal")
    from pure_courses.loop.closed_loop import ClosedLoop

    cfg = LoopConfig(friction=False, pi=PIConfig(enabled=True))
    loop = ClosedLoop(prof, "baseline", config=cfg)
    # The rider's PD in the matrix uses the nominal profile's gains; no delay matters at rest.
    loop.reset(tilt_f=math.radians(0.5))
    m = _closed_loop_matrix(prof.mass_kg, prof.height_m, True, 600.0, 80.0)
    z = np.zeros(8)
    z[1] = math.radians(0.5)
    z[6] = np.nan
    for _ in range(60):
        loop.step(0.0, 0.0, 0.0)
        if np.isnan(z[6]):  # first period: no prediction yet (e = 0)
            z[6] = z[3]
        z = m @ z
    np.testing.assert_allclose(loop.x_f[1], z[1], atol=2e-5)


def test_recovers_from_five_degrees(make_loop):
    loop = make_loop("baseline")
    loop.reset(tilt_f=math.radians(5.0))
    out = ride(loop, 4.0)
    after = out["t"] >= 3.0
    assert np.abs(np.degrees(out["theta_f"][after])).max() < 0.5
    assert out["motors_peak"].max() <= loop.wheels.limit_nm + 1e-9
    assert np.abs(out["x"]).max() < 0.5
    assert np.abs(out["v_f"][after]).max() < 0.05


def test_yaw_design_gives_a_moderate_spin_torque():
    y = design_yaw()
    assert y.k1z > 0 and y.k2z > 0
    assert y.k1z * math.radians(10) < 15.0
