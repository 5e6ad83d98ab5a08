"""The braking optimal control problem (SPEC §14): formulation, identities, failures, cross-check."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pure_courses.control import nominal_designs
from pure_courses.model import OmniwheelMap, params_for_rider
from pure_courses.study.braking import BrakingProblem, StudyConfig
from pure_courses.study.crosscheck import replay
from pure_courses.study.sweep import solve_chain

DESIGN = nominal_designs()[0]
COARSE = StudyConfig(nodes_per_second=10)


def test_cruise_is_the_closed_form_steady_state(nominal):
    """HICS-1 cruise: tau = 0 gives theta = -nu k3 phi_dot / k1; the COM is over the ball,
    (m_C l_C + m_R h) sin(theta) + m_R l_R sin(theta + zeta) = 0; and the hip torque holds
    the torso, tau_R = -g m_R l_R sin(theta + zeta)."""
    prob = BrakingProblem("hics1", nominal, COARSE)
    p = prob.params.planar
    phi_dot = 1.4 / p.r
    for nu in (0.0, 0.4, 1.0):
        c = prob.cruise(nu)
        assert c.feasible
        assert c.theta == pytest.approx(-nu * DESIGN.k3 * phi_dot / DESIGN.k1, abs=1e-12)
        com = (p.m_C * p.l_C + p.m_R * p.h) * math.sin(c.theta) + p.m_R * p.l_R * math.sin(
            c.theta + c.zeta
        )
        assert com == pytest.approx(0.0, abs=1e-10)
        assert c.tau_R == pytest.approx(-p.g * p.m_R * p.l_R * math.sin(c.theta + c.zeta))
    # Baseline-strength speed feedback: tilted back, leaning forward (SPEC §5.2 physics).
    c = prob.cruise(1.0)
    assert c.theta < math.radians(-4) and c.zeta > math.radians(15)


def test_objective_is_raw_trapezoid_J_and_constraints_hold(nominal):
    prob = BrakingProblem("hacs1", nominal, COARSE)
    res = prob.solve(0.7)
    assert res.feasible and res.status == "Solve_Succeeded"
    tr, b = res.trajectory, prob.bounds
    x, u = tr.x, tr.tau_R
    run = (
        (x[:, 2] / b.zeta_rom_rad) ** 2
        + (x[:, 0] / b.phi_max_rad) ** 2
        + (x[:, 5] / b.zeta_dot_max_rad_s) ** 2
        + (u / b.tau_R_max_nm) ** 2
    )
    w = np.full(len(tr.t), tr.t[1] - tr.t[0])
    w[0] = w[-1] = 0.5 * w[0]
    assert res.J == pytest.approx(float(w @ run), rel=1e-9)
    assert b.phi_max_rad == pytest.approx(4.8 / prob.r)
    # Start in the cruise, end at rest; bounds respected.
    assert tr.speed_mps[0] == pytest.approx(1.4)
    np.testing.assert_allclose(x[-1, 3:], 0.0, atol=1e-9)
    assert 0.5 <= res.final_time_s <= 6.0
    lo, hi = nominal.sagittal_range_rad
    assert x[:, 2].min() >= lo - 1e-6 and x[:, 2].max() <= hi + 1e-6
    assert np.abs(u).max() <= nominal.torso.max_torque_nm + 1e-6
    limit = OmniwheelMap(params_for_rider(60, 1.8)).single_axis_limit_nm
    assert np.abs(tr.tau).max() <= limit + 1e-6
    # The closed loop holds at the collocation points: the trapezoid rule integrates f.
    f = prob.funcs.dynamics
    fx = np.column_stack([np.asarray(f(x[j], u[j], 0.7)).ravel() for j in range(len(tr.t))])
    defect = x[1:] - x[:-1] - 0.5 * w[1] * (fx[:, 1:] + fx[:, :-1]).T
    assert np.abs(defect).max() < 1e-7
    # Braking metrics are consistent with the trajectory.
    assert 0 < res.braking_time_s < res.final_time_s
    k = np.searchsorted(tr.t, res.braking_time_s)
    assert abs(tr.speed_mps[k - 1]) >= 0.05 > abs(tr.speed_mps[k])
    assert res.rom_deg == pytest.approx(math.degrees(np.ptp(x[:, 2])))


@pytest.mark.slow
def test_scheme_identities_give_equal_J(nominal):
    """HICS1(1) = HACS1(0) = baseline and HICS1(0) = HICS2(0) (SPEC §5.2) as optimal J; and
    the comparison can fail: at nu = 0.5 HICS1 and HICS2 differ."""
    cfg = COARSE
    base = BrakingProblem("baseline", nominal, cfg).solve(0.0).J
    hics1 = BrakingProblem("hics1", nominal, cfg)
    hics2 = BrakingProblem("hics2", nominal, cfg)
    assert hics1.solve(1.0).J == pytest.approx(base, rel=1e-6)
    assert BrakingProblem("hacs1", nominal, cfg).solve(0.0).J == pytest.approx(base, rel=1e-6)
    assert hics1.solve(0.0).J == pytest.approx(hics2.solve(0.0).J, rel=1e-6)
    assert abs(hics1.solve(0.5).J - hics2.solve(0.5).J) > 0.05


def test_warm_start_finds_the_cold_optimum(nominal):
    prob = BrakingProblem("hics1", nominal, COARSE)
    cold = prob.solve(0.6)
    warm = prob.solve(0.6, prob.solve(0.5))
    assert warm.start == "warm"
    assert warm.J == pytest.approx(cold.J, rel=1e-6)
    assert warm.iterations < cold.iterations


def test_cannot_cruise_is_a_row_not_an_error(nominal):
    """A rider with 12 deg of forward lean cannot hold HICS-1 at nu = 1 at 1.4 m/s (it needs
    18 deg): reported as failed='cruise'; at nu = 0.2 the cruise (3.6 deg) is fine."""
    torso = dataclasses.replace(nominal.torso, lean_forward_rad=math.radians(12))
    stiff = dataclasses.replace(nominal, torso=torso)
    rows = solve_chain("hics1", [0.2, 1.0], stiff, StudyConfig(nodes_per_second=4))
    assert rows[0].feasible
    bad = rows[1]
    assert not bad.feasible and bad.failed == "cruise"
    assert "lean" in bad.reason and "12.0" in bad.reason
    assert math.isnan(bad.J) and bad.cruise_lean_deg == pytest.approx(18.2, abs=0.1)


def test_cannot_stop_is_a_row_not_an_error(nominal):
    """No stop from 1.4 m/s within 1 s: the cruise is fine, the stop is not (failed='stop')."""
    res = BrakingProblem("hics1", nominal, StudyConfig(t_max_s=1.0, nodes_per_second=10)).solve(0.5)
    assert not res.feasible and res.failed == "stop"
    assert "IPOPT" in res.reason and math.isfinite(res.cruise_lean_deg)


@pytest.mark.slow
def test_hermite_simpson_agrees_with_trapezoidal(nominal):
    """The two transcriptions converge to the same optimum (J within 1 %)."""
    trap = BrakingProblem("hacs1", nominal, StudyConfig(nodes_per_second=20)).solve(1.0)
    hs = BrakingProblem(
        "hacs1", nominal, StudyConfig(nodes_per_second=10, collocation="hermite-simpson")
    ).solve(1.0)
    assert hs.J == pytest.approx(trap.J, rel=0.01)
    assert hs.braking_time_s == pytest.approx(trap.braking_time_s, abs=0.02)


@pytest.mark.slow
def test_cross_check_through_time_stepping_simulator(full_study, nominal):
    """HACS-1's best trajectory replayed at 200 Hz (RK4, BalancePlane with PI off) with its hip
    torque and a light torso stabiliser stops within a few cm of the collocation result."""
    best = full_study.best("hacs1")
    rep = replay(best, nominal)
    assert rep.final_speed_mps < 0.02
    assert rep.settled_travel_error_m < 0.05
    assert rep.travel_error_m < 0.05
    assert rep.max_speed_error_mps < 0.1
    # It is a real stop: from the cruise, over more than a metre.
    assert rep.x[0, 3] * best.trajectory.ball_radius_m == pytest.approx(1.4)
    assert best.braking_distance_m > 1.0
