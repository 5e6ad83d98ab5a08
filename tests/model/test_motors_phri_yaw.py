"""Omniwheel map (§3.5), interaction wrench (§3.4) and yaw (§3.3)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pure_courses.model import (
    OmniwheelMap,
    PlanarModel,
    YawModel,
    body_to_world,
    combine_wrench,
    nominal_params,
    plane_wrench,
)

P = nominal_params()
WHEELS = OmniwheelMap(P)
torque = st.floats(-200.0, 200.0)


def test_single_axis_limit_near_spec_value():
    assert WHEELS.single_axis_limit_nm == pytest.approx(38.5, abs=0.2)
    # Exactly at that frontal torque one motor sits at its limit.
    motors = WHEELS.to_motors(0.0, WHEELS.single_axis_limit_nm, 0.0)
    assert max(abs(m) for m in motors) == pytest.approx(WHEELS.limit_nm)


@settings(max_examples=200, deadline=None)
@given(f=torque, l_=torque, z=torque)
@pytest.mark.slow
def test_round_trip_and_direction_preserving_saturation(f, l_, z):
    applied, motors, scale = WHEELS.saturate(f, l_, z)
    assert max(abs(m) for m in motors) <= WHEELS.limit_nm * (1 + 1e-12)
    np.testing.assert_allclose(WHEELS.to_planar(*motors), applied, atol=1e-9)
    if scale == 1.0:
        np.testing.assert_allclose(applied, (f, l_, z), atol=1e-12)
    else:
        assert 0 < scale < 1
        want = np.array([f, l_, z])
        got = np.array(applied)
        # Same direction: parallel and not reversed.
        assert np.linalg.norm(np.cross(got, want)) <= 1e-9 * np.linalg.norm(want) ** 2
        assert got @ want > 0


def test_round_trip_below_limit_is_identity():
    motors = WHEELS.to_motors(10.0, -7.0, 3.0)
    np.testing.assert_allclose(WHEELS.to_planar(*motors), (10.0, -7.0, 3.0), atol=1e-12)


@pytest.mark.parametrize("zeta_deg", [5.0, 10.0, 20.0])
def test_static_forward_lean_interaction_moment(zeta_deg):
    """Hold a lean zeta with theta = 0 fully static (device pinned by an external force):
    find (tau, tau_R, F) that make every acceleration zero, then read the wrench."""
    model = PlanarModel(P)
    pl = P.planar
    q, dq = [0.0, 0.0, math.radians(zeta_deg)], [0.0, 0.0, 0.0]

    def acc(v):
        return model.accel(q, dq, v[:2], f_ext=v[2])

    base = acc(np.zeros(3))
    jac = np.column_stack([acc(e) - base for e in np.eye(3)])
    v = np.linalg.solve(jac, -base)
    ddq = acc(v)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-9)
    w = plane_wrench(P, (0.0, *q[1:], *dq), tuple(ddq), v[1])
    assert w.tau_p > 0
    assert w.tau_p == pytest.approx(pl.m_R * pl.g * pl.l_R * math.sin(q[2]), rel=1e-9)
    assert w.force_h == pytest.approx(0.0, abs=1e-9)


def test_interaction_moment_when_the_ball_accelerates():
    """Holding theta at 0 while the ball accelerates under the lean: the torso's inertia
    lowers the moment below the static value, by M13 * phi_ddot."""
    model = PlanarModel(P)
    pl = P.planar
    q, dq = [0.0, 0.0, math.radians(10.0)], [0.0, 0.0, 0.0]
    base = model.accel(q, dq, [0, 0])[1:]
    jac = np.column_stack([model.accel(q, dq, e)[1:] - base for e in np.eye(2)])
    u = np.linalg.solve(jac, -base)
    ddq = model.accel(q, dq, u)
    w = plane_wrench(P, (0.0, *q[1:], *dq), tuple(ddq), u[1])
    static = pl.m_R * pl.g * pl.l_R * math.sin(q[2])
    m13 = model.mass_matrix(q)[0, 2]
    assert ddq[0] > 0
    assert w.tau_p == pytest.approx(static - m13 * ddq[0], rel=1e-9)
    assert w.force_h == pytest.approx(-pl.m_R * pl.r * ddq[0], rel=1e-9)


def test_upright_rest_wrench_is_the_torso_weight():
    w = plane_wrench(P, (0.0,) * 6, (0.0, 0.0, 0.0), 0.0)
    u_p = combine_wrench(P, w, w)
    assert u_p.F_pz == pytest.approx(-P.planar.m_R * P.planar.g)
    assert u_p.F_pf == 0 and u_p.tau_pl == 0


def test_yaw_exact_step_matches_ode_and_friction_limits_rate():
    yaw = YawModel(P)
    psi, rate = 0.0, 0.0
    for _ in range(2000):  # 10 s at 5 ms with 3 N m held
        psi, rate = yaw.step(psi, rate, 3.0, 0.005)
    assert rate == pytest.approx(3.0 / P.yaw.b_z, rel=1e-5)
    # Against fine explicit integration for 0.5 s.
    p2, r2 = 0.0, 0.0
    for _ in range(50000):
        r2 += yaw.accel(r2, 3.0) * 1e-5
        p2 += r2 * 1e-5
    p1, r1 = yaw.step(0.0, 0.0, 3.0, 0.5)
    assert p1 == pytest.approx(p2, rel=1e-3) and r1 == pytest.approx(r2, rel=1e-3)


def test_body_to_world_rotation():
    assert body_to_world(math.pi / 2, 1.0, 0.0) == pytest.approx((0.0, 1.0))
    assert body_to_world(math.pi / 2, 0.0, 1.0) == pytest.approx((-1.0, 0.0))
