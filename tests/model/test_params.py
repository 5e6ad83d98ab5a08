"""SPEC §3.1 nominal numbers and the rider/chassis combination."""

import pytest

from pure_courses.errors import ConfigError
from pure_courses.model import load_drivetrain, nominal_params, params_for_rider


def test_nominal_numbers_of_spec():
    p = nominal_params().planar
    assert p.m_R == pytest.approx(40.68, abs=5e-3)
    assert p.l_R == pytest.approx(0.3245, abs=5e-5)
    assert p.I_R == pytest.approx(2.690, abs=5e-4)
    assert p.m_C == pytest.approx(49.32, abs=5e-3)
    assert p.l_C == pytest.approx(0.2862, abs=5e-5)
    assert p.I_C == pytest.approx(1.769, abs=5e-4)
    assert p.total_mass_kg == pytest.approx(93.6, abs=5e-3)
    assert p.r == pytest.approx(2.0 / 17.6, rel=1e-12)


def test_rigid_merge_conserves_mass_and_first_moment():
    p = params_for_rider(79.0, 1.78).planar
    rig = p.rigid()
    assert rig.m_C == pytest.approx(p.m_C + p.m_R)
    assert rig.m_C * rig.l_C == pytest.approx(p.m_C * p.l_C + p.m_R * (p.h + p.l_R))
    # Inertia about the combined COM is at least the sum of the segment inertias.
    assert rig.I_C > p.I_C + p.I_R


def test_heavier_rider_moves_chassis_com_toward_seat():
    light, heavy = params_for_rider(50, 1.6).planar, params_for_rider(79, 1.78).planar
    assert light.l_C < heavy.l_C < light.h
    assert heavy.m_R > light.m_R


def test_bad_rider_and_bad_file(tmp_path):
    with pytest.raises(ValueError):
        params_for_rider(-1.0, 1.7)
    bad = tmp_path / "dt.yaml"
    bad.write_text("ball_radius_m: 0.1\nball_mas_kg: 3\n")
    with pytest.raises(ConfigError, match="ball_mas_kg"):
        load_drivetrain(str(bad))
