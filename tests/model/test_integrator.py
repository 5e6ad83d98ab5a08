"""Fixed-step integration with sub-steps against scipy's solve_ivp at tight tolerance."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

from pure_courses.model import PlanarModel, nominal_params

DT = 0.005  # control period [s], inputs held (zero-order hold)
T_END = 3.0
MODEL = PlanarModel(nominal_params())


def _gains():
    a, b = MODEL.linearize_rigid()
    ad, bd, *_ = cont2discrete((a, b, np.eye(4), np.zeros((4, 1))), DT)
    q = np.diag([0.0, 1 / math.radians(5) ** 2, 1 / 8.0**2, 1 / math.radians(30) ** 2])
    r = np.array([[1 / 38.5**2]])
    s = solve_discrete_are(ad, bd, q, r)
    return np.linalg.solve(r + bd.T @ s @ bd, bd.T @ s @ ad)[0]


K = _gains()


def _control(x, t):
    """Balance with a forward speed command and a torso PD tracking a lean wave."""
    _phi, th, ze, dphi, dth, dze = x
    tau = -(K[1] * th + K[2] * (dphi - 4.0 * min(t, 1.0)) + K[3] * dth)
    zeta_ref = math.radians(8.0) * math.sin(2.0 * t)
    tau_r = 400.0 * (zeta_ref - ze) - 60.0 * dze
    return tau, tau_r


def _run_fixed(substeps, method):
    x = (0.0, math.radians(5.0), 0.0, 0.0, 0.0, 0.0)
    out = [x]
    for k in range(round(T_END / DT)):
        u = _control(x, k * DT)
        x = MODEL.step(x, u[0], u[1], 0.0, DT, substeps=substeps, method=method)
        out.append(x)
    return np.array(out)


def _run_reference():
    x = np.array([0.0, math.radians(5.0), 0.0, 0.0, 0.0, 0.0])
    out = [x]
    for k in range(round(T_END / DT)):
        u = _control(x, k * DT)

        def f(_t, s, u=u):
            return np.concatenate([s[3:], MODEL.accel(s[:3], s[3:], u)])

        x = solve_ivp(f, (0, DT), x, method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        out.append(x)
    return np.array(out)


@pytest.fixture(scope="module")
def reference():
    return _run_reference()


def _errors(traj, ref):
    travel = np.abs(traj[:, 0] - ref[:, 0]).max() * MODEL.params.r
    tilt = math.degrees(np.abs(traj[:, 1] - ref[:, 1]).max())
    return travel, tilt


@pytest.mark.parametrize(("method", "substeps"), [("euler", 5), ("midpoint", 1), ("rk4", 1)])
def test_fixed_step_close_to_solve_ivp(reference, method, substeps):
    traj = _run_fixed(substeps, method)
    # The ride is not trivial: the ball travels and the tilt recovers from 5 degrees.
    assert traj[-1, 0] * MODEL.params.r > 0.5
    travel, tilt = _errors(traj, reference)
    assert travel < 1e-3  # 1 mm of ball travel
    assert tilt < 0.05  # degrees


@pytest.mark.parametrize(("method", "substeps"), [("euler", 5), ("midpoint", 1), ("rk4", 1)])
def test_halving_the_step_changes_little(method, substeps):
    coarse = _run_fixed(substeps, method)
    fine = _run_fixed(2 * substeps, method)
    travel, tilt = _errors(coarse, fine)
    assert travel < 1e-3 and tilt < 0.05
