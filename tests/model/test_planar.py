"""Planar equations of motion: structure, energy, linearisation, forces (SPEC §3.2)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from pure_courses.model import PlanarModel, nominal_params, params_for_rider

NOMINAL = PlanarModel(nominal_params())
FRICTIONLESS = PlanarModel(nominal_params(friction=False))

angle = st.floats(-1.2, 1.2)
rate = st.floats(-5.0, 5.0)


@settings(max_examples=200, deadline=None)
@given(th=angle, ze=angle, mass=st.floats(50, 79), height=st.floats(1.6, 1.78))
@pytest.mark.slow
def test_mass_matrix_symmetric_positive_definite(th, ze, mass, height):
    m = PlanarModel(params_for_rider(mass, height)).mass_matrix([0.3, th, ze])
    np.testing.assert_allclose(m, m.T, rtol=0, atol=0)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@settings(max_examples=100, deadline=None)
@given(th=angle, ze=angle, dth=rate, dze=rate, dphi=rate, tau=st.floats(-40, 40))
def test_accel_solves_the_equations(th, ze, dth, dze, dphi, tau):
    q, dq, u = [0.0, th, ze], [dphi, dth, dze], [tau, -tau / 3]
    ddq = NOMINAL.accel(q, dq, u, f_ext=12.0)
    lhs = NOMINAL.mass_matrix(q) @ ddq + NOMINAL.bias(q, dq)
    rhs = (
        np.array([u[0], -u[0], u[1]])
        + NOMINAL.external_forces(q, 12.0)
        + NOMINAL.friction_forces(dq)
    )
    np.testing.assert_allclose(lhs, rhs, atol=1e-9 * max(1.0, np.abs(rhs).max()))


def _rhs(model, u=(0.0, 0.0)):
    def f(_t, x):
        return np.concatenate([x[3:], model.accel(x[:3], x[3:], u)])

    return f


def test_energy_conserved_without_friction():
    x0 = np.array([0.0, math.radians(10), 0.0, 0.0, 0.0, 0.0])
    sol = solve_ivp(
        _rhs(FRICTIONLESS), (0, 5), x0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )
    e0 = FRICTIONLESS.energy(x0[:3], x0[3:])
    energies = [FRICTIONLESS.energy(x[:3], x[3:]) for x in sol.sol(np.linspace(0, 5, 200)).T]
    # The pendulum really moved: it fell far from 10 degrees.
    assert np.abs(sol.y[1]).max() > math.radians(60)
    assert max(abs(e - e0) for e in energies) / abs(e0) < 1e-6


def test_friction_removes_energy_monotonically():
    x = (0.0, 0.05, -0.1, 4.0, -1.0, 0.5)
    energies = [NOMINAL.energy(x[:3], x[3:])]
    for _ in range(400):  # 2 s with RK4 at 1 ms
        x = NOMINAL.step(x, 0.0, 0.0, 0.0, 0.005, substeps=5, method="rk4")
        energies.append(NOMINAL.energy(x[:3], x[3:]))
    drops = np.diff(energies)
    assert drops.max() <= 1e-9
    assert energies[-1] < energies[0] - 1.0


def _fd_linearization(model):
    eps = 1e-6
    a = np.zeros((6, 6))
    b = np.zeros((6, 2))

    def f(x, u):
        return np.concatenate([x[3:], model.accel(x[:3], x[3:], u)])

    for i in range(6):
        d = np.zeros(6)
        d[i] = eps
        a[:, i] = (f(d, np.zeros(2)) - f(-d, np.zeros(2))) / (2 * eps)
    for i in range(2):
        d = np.zeros(2)
        d[i] = eps
        b[:, i] = (f(np.zeros(6), d) - f(np.zeros(6), -d)) / (2 * eps)
    return a, b


def test_linearize_matches_finite_differences():
    a, b = FRICTIONLESS.linearize()
    a_fd, b_fd = _fd_linearization(FRICTIONLESS)
    np.testing.assert_allclose(a, a_fd, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(b, b_fd, rtol=1e-6, atol=1e-6)
    # The friction flag does not change the design model.
    np.testing.assert_allclose(NOMINAL.linearize()[0], a)


def test_open_loop_poles_are_inverted_pendulum_pairs():
    eig = np.linalg.eigvals(FRICTIONLESS.linearize()[0])
    unstable = sorted(e.real for e in eig if e.real > 1e-6)
    stable = sorted(-e.real for e in eig if e.real < -1e-6)
    assert len(unstable) == 2  # chassis and torso modes, each mirrored
    np.testing.assert_allclose(unstable, stable, rtol=1e-9)
    assert np.allclose(np.imag(eig), 0.0)
    assert sum(abs(e) < 1e-9 for e in eig) == 2  # cyclic phi: double pole at 0
    # Torso held rigid: the classic ballbot, exactly one unstable pole.
    eig_r = np.linalg.eigvals(FRICTIONLESS.linearize_rigid()[0])
    assert sum(e.real > 1e-6 for e in eig_r) == 1


def test_rigid_linearization_equals_merged_two_body_model():
    """Holding zeta = 0 in the 3-body model gives the two-body ballbot with merged torso."""
    rig = nominal_params(friction=False).planar.rigid()
    merged = PlanarModel(rig)
    m2 = merged.mass_matrix([0, 0, 0])[:2, :2]  # the massless zeta dof of `rig` is unused
    a_ref = np.zeros((4, 4))
    a_ref[:2, 2:] = np.eye(2)
    a_ref[2:, 1] = np.linalg.solve(m2, [0.0, rig.g * rig.m_C * rig.l_C])
    b_ref = np.zeros((4, 1))
    b_ref[2:, 0] = np.linalg.solve(m2, [1.0, -1.0])
    a_r, b_r = FRICTIONLESS.linearize_rigid()
    np.testing.assert_allclose(a_r, a_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b_r, b_ref, rtol=1e-12, atol=1e-12)


def test_backward_wall_force_decelerates_the_ball():
    x0 = (0.0, 0.0, 0.0, 8.0, 0.0, 0.0)  # rolling forward at ~0.9 m/s, upright
    free = NOMINAL.step(x0, 0.0, 0.0, 0.0, 0.2, substeps=200, method="rk4")
    pushed = NOMINAL.step(x0, 0.0, 0.0, -300.0, 0.2, substeps=200, method="rk4")
    assert NOMINAL.accel([0, 0, 0], [8.0, 0, 0], [0, 0], f_ext=-300.0)[0] < 0
    assert pushed[3] < free[3] - 1.0
    assert pushed[0] < free[0]


def test_lean_and_tilt_signs():
    # A forward-leaning torso (zeta > 0) pulls the chassis forward (theta_ddot > 0) under gravity.
    acc = FRICTIONLESS.accel([0, 0, 0.2], [0, 0, 0], [0, 0])
    assert acc[1] > 0 or acc[2] > 0
    # Positive drivetrain torque rolls the ball forward and tilts the chassis back.
    acc = FRICTIONLESS.accel([0, 0, 0], [0, 0, 0], [10.0, 0.0])
    assert acc[0] > 0 and acc[1] < 0


def test_step_rejects_unknown_integrator():
    with pytest.raises(ValueError, match="rk4"):
        NOMINAL.step((0,) * 6, 0, 0, 0, 0.005, method="leapfrog")
