"""The symbolic closed loop of the study against the numeric model and controller.

The study writes the EOM of SPEC §3.2 and the scheme laws of §5.2 again, in CasADi symbols; these
tests hold them to the time-stepping implementations (frictionless, PI off) to 1e-9.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from pure_courses.control import BalancePlane, PIConfig, make_scheme, nominal_designs
from pure_courses.model import PlanarModel, params_for_rider
from pure_courses.study.symbolic import (
    closed_loop_functions,
    drive_torque_sx,
    planar_accel_sx,
    scheme_law_sx,
)

DESIGN = nominal_designs()[0]
PHI_DOT_MAX = 17.6
TAU_P_REF = 48.5
SENS = {"baseline": None, "hics1": "nu", "hics2": "nu", "hacs1": "nu_p"}


def _accel_function(params):
    q, dq, u = ca.SX.sym("q", 3), ca.SX.sym("dq", 3), ca.SX.sym("u", 2)
    return ca.Function("a", [q, dq, u], [planar_accel_sx(params, q, dq, u)])


@pytest.mark.parametrize("rider", [(60.0, 1.80), (79.0, 1.60), (50.0, 1.78)])
def test_symbolic_eom_equals_planar_model(rider):
    params = params_for_rider(*rider, friction=False)
    model = PlanarModel(params)
    accel = _accel_function(params)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(300):
        q = rng.uniform(-1.2, 1.2, 3)
        dq = rng.uniform(-6.0, 6.0, 3) * np.array([3.0, 1.0, 1.0])
        u = rng.uniform(-70.0, 70.0, 2)
        ours = np.asarray(accel(q, dq, u)).ravel()
        ref = model.accel(q, dq, u)
        worst = max(worst, np.abs(ours - ref).max() / max(1.0, np.abs(ref).max()))
    assert worst < 1e-9
    # The comparison exercises every term: a random state gives large accelerations.
    assert np.abs(model.accel([0, 0.8, -0.9], [20, 4, -5], [30, -40])).max() > 10


def test_symbolic_eom_solves_mass_matrix_form():
    """M(q) q_ddot + c + g = B u with the numeric model's M and bias."""
    params = params_for_rider(60.0, 1.80, friction=False)
    model = PlanarModel(params)
    accel = _accel_function(params)
    q, dq, u = [0.3, 0.2, -0.4], [5.0, -1.0, 2.0], [12.0, -30.0]
    ddq = np.asarray(accel(q, dq, u)).ravel()
    lhs = model.mass_matrix(q) @ ddq + model.bias(q, dq)
    np.testing.assert_allclose(lhs, [u[0], -u[0], u[1]], atol=1e-10)


@pytest.mark.parametrize("scheme", ["baseline", "hics1", "hics2", "hacs1"])
def test_symbolic_law_equals_scheme_law(scheme):
    nu, tt, pd = ca.SX.sym("nu"), ca.SX.sym("tt"), ca.SX.sym("pd")
    law = ca.Function("law", [nu, tt, pd], list(scheme_law_sx(scheme, nu, tt, pd, DESIGN.k3, 17.6)))
    rng = np.random.default_rng(3)
    for _ in range(200):
        s, tau_tilde, phi_dot = rng.uniform(0, 1), rng.uniform(-1, 1), rng.uniform(-20, 20)
        kw = {SENS[scheme]: float(s)} if SENS[scheme] else {}
        ref = make_scheme(scheme, PHI_DOT_MAX, **kw).law(tau_tilde, phi_dot, DESIGN.k3, 0.005)
        ours = [float(v) for v in law(s, tau_tilde, phi_dot)]
        np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("scheme", ["baseline", "hics1", "hics2", "hacs1"])
def test_symbolic_drive_torque_equals_balance_plane(scheme):
    """tau of the study equals the controller's first command with the PI loop off, also where
    tau_tilde = clip(-tau_R / tau_p_ref, -1, 1) saturates."""
    x, tau_R, nu = ca.SX.sym("x", 6), ca.SX.sym("tau_R"), ca.SX.sym("nu")
    tau = ca.Function(
        "tau", [x, tau_R, nu], [drive_torque_sx(scheme, DESIGN, x, tau_R, nu, TAU_P_REF, 17.6)]
    )
    rng = np.random.default_rng(11)
    saturated = 0
    for _ in range(200):
        s = float(rng.uniform(0, 1))
        xs = rng.uniform(-1, 1, 6) * np.array([5, 0.2, 0.3, 15, 1, 1])
        tr = float(rng.uniform(-80, 80))
        kw = {SENS[scheme]: s} if SENS[scheme] else {}
        plane = BalancePlane(
            DESIGN, make_scheme(scheme, PHI_DOT_MAX, **kw), PIConfig(enabled=False)
        )
        tau_tilde = max(-1.0, min(1.0, -tr / TAU_P_REF))
        saturated += abs(tr) > TAU_P_REF
        ref = plane.update(xs[1], xs[4], xs[3], tau_tilde)
        assert float(tau(xs, tr, s)) == pytest.approx(ref, rel=1e-12, abs=1e-9)
    assert saturated > 20


def test_closed_loop_composes_plant_and_law():
    params = params_for_rider(60.0, 1.80, friction=False)
    model = PlanarModel(params)
    funcs = closed_loop_functions("hacs1", params, DESIGN, TAU_P_REF, PHI_DOT_MAX)
    xs = np.array([1.0, 0.05, 0.2, 12.0, -0.3, 0.4])
    tau = float(funcs.drive_torque(xs, -20.0, 0.6))
    xdot = np.asarray(funcs.dynamics(xs, -20.0, 0.6)).ravel()
    np.testing.assert_allclose(xdot[:3], xs[3:])
    np.testing.assert_allclose(xdot[3:], model.accel(xs[:3], xs[3:], [tau, -20.0]), atol=1e-10)
    expected = -DESIGN.k1 * 0.05 - DESIGN.k2 * -0.3 + DESIGN.k3 * (17.6 * 0.6 * 20 / 48.5 - 12)
    assert tau == pytest.approx(expected)
    assert math.isfinite(tau)
