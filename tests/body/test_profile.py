"""Rider profiles: loading, SI conversion, round trips, shipped-profile rules, refused files."""

from __future__ import annotations

import dataclasses
import doctest
import math
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

import pure_courses.body.profile as profile_module
from pure_courses.body import (
    RiderProfile,
    derived_tau_p_ref_nm,
    list_profiles,
    load_profile,
    nominal_profile,
    parse_profile,
    profile_from_text,
    rider_models_dir,
)
from pure_courses.errors import ConfigError

MALFORMED = Path(__file__).parent / "malformed"
REQUIRED_PROFILES = {
    "nominal",
    "ab-novice",
    "ab-experienced",
    "mwcu-novice",
    "mwcu-experienced",
    "light",
    "heavy",
}

# SPEC.md §6.1 reference example, verbatim.
SPEC_EXAMPLE = """\
name: mwcu-novice
group: manual_wheelchair_user      # able_bodied | manual_wheelchair_user
experience: novice                 # novice | experienced
mass_kg: 63
height_m: 1.70
torso:
  lean_forward_deg: 16             # ROM = forward + backward
  lean_backward_deg: 9
  lean_side_deg: 10
  max_torque_nm: 55
  max_lean_rate_deg_s: 40
  twist_deg: 30
  twist_rate_deg_s: 60
reaction_delay_s: 0.30
neuromuscular: {kp_nm_per_rad: 400, kd_nm_s_per_rad: 60}
cruise_speed_mps: 0.9
noise: {lean_deg: 0.3}
sensitivities: {nu_p: 0.5, nu_i: 0.1, nu: 0.5, nu_z: 0.8}
"""


def _spec_dict() -> dict:
    return yaml.safe_load(SPEC_EXAMPLE)


def _without_source(p: RiderProfile) -> RiderProfile:
    return dataclasses.replace(p, source_path="", source_text="")


# --- shipped profiles -----------------------------------------------------------------------


def test_required_profiles_are_shipped() -> None:
    assert set(list_profiles()) >= REQUIRED_PROFILES
    assert list_profiles() == sorted(list_profiles())


@pytest.mark.parametrize("name", sorted(REQUIRED_PROFILES))
def test_shipped_profile_loads_and_round_trips(name: str) -> None:
    p = load_profile(name)
    assert p.name == name  # file stem and name agree
    again = parse_profile(p.to_dict())
    assert again == p
    assert _without_source(again) == _without_source(p)
    assert again.source_path == "<string>"
    assert p.source_path.endswith(f"{name}.yaml")
    assert p.source_text == (rider_models_dir() / f"{name}.yaml").read_text(encoding="utf-8")
    # Through YAML text as well, as a recording would carry it.
    assert profile_from_text(yaml.safe_dump(p.to_dict(), sort_keys=False)) == p
    # The recorded source text reproduces the profile.
    assert profile_from_text(p.source_text) == p


@pytest.mark.parametrize("name", sorted(REQUIRED_PROFILES))
def test_shipped_profile_can_ride_the_braking_test(name: str) -> None:
    p = load_profile(name)
    assert 0.8 <= p.cruise_speed_mps <= 1.2
    assert p.torso.lean_forward_rad >= math.radians(12.0)
    s = p.sensitivities
    assert 0.5 <= s.nu_p <= 0.8
    assert 0.05 <= s.nu_i <= 0.2
    assert 0.3 <= s.nu <= 0.6
    assert 0.6 <= s.nu_z <= 1.0
    assert 0.0 < p.tau_p_ref_nm <= p.max_torque_nm


def test_to_dict_is_the_file_shape_in_degrees() -> None:
    p = load_profile("mwcu-novice")
    d = p.to_dict()
    spec = _spec_dict()
    for key, value in spec.items():
        if isinstance(value, dict):
            for sub, v in value.items():
                assert d[key][sub] == v, f"{key}.{sub}"
        else:
            assert d[key] == value, key
    # Optional keys come back resolved, so a recorded profile is complete.
    assert d["torso"]["twist_time_constant_s"] == 0.25
    assert d["torso"]["soft_limit_stiffness_nm_per_rad"] == 3000.0
    assert d["tau_p_ref_nm"] == pytest.approx(p.tau_p_ref_nm)


def test_mwcu_novice_is_the_spec_example() -> None:
    shipped = load_profile("mwcu-novice")
    from_spec = profile_from_text(SPEC_EXAMPLE)
    assert dataclasses.replace(shipped, description="") == from_spec


def test_nominal_is_the_tuning_rider() -> None:
    p = nominal_profile()
    assert p is nominal_profile()  # cached
    assert (p.mass_kg, p.height_m) == (60.0, 1.80)
    assert (p.group, p.experience) == ("able_bodied", "experienced")
    assert math.degrees(p.lean_rom_rad) == pytest.approx(35.0, abs=1.0)
    assert p.max_torque_nm == pytest.approx(70.0)


def test_wheelchair_users_have_less_rom_and_torque_than_able_bodied() -> None:
    for experience in ("novice", "experienced"):
        mwcu = load_profile(f"mwcu-{experience}")
        ab = load_profile(f"ab-{experience}")
        assert mwcu.lean_rom_rad < ab.lean_rom_rad
        assert mwcu.torso.lean_side_rad < ab.torso.lean_side_rad
        assert mwcu.max_torque_nm < ab.max_torque_nm
    assert math.degrees(load_profile("mwcu-novice").lean_rom_rad) == pytest.approx(25.0)


@pytest.mark.parametrize("group", ["ab", "mwcu"])
def test_experienced_riders_react_faster_and_ride_firmer(group: str) -> None:
    novice = load_profile(f"{group}-novice")
    expert = load_profile(f"{group}-experienced")
    assert novice.experience == "novice" and expert.experience == "experienced"
    assert expert.reaction_delay_s < novice.reaction_delay_s
    assert expert.neuromuscular.kp_nm_per_rad > novice.neuromuscular.kp_nm_per_rad
    assert expert.cruise_speed_mps > novice.cruise_speed_mps
    assert expert.lean_noise_rad <= novice.lean_noise_rad


def test_light_and_heavy_span_the_robustness_range() -> None:
    light, heavy = load_profile("light"), load_profile("heavy")
    assert (light.mass_kg, light.height_m) == (50.0, 1.60)
    assert (heavy.mass_kg, heavy.height_m) == (79.0, 1.78)


# --- SI conversion and convenience properties ------------------------------------------------


def test_angles_are_stored_in_radians() -> None:
    p = profile_from_text(SPEC_EXAMPLE)
    t = p.torso
    assert t.lean_forward_rad == math.radians(16)
    assert t.lean_backward_rad == math.radians(9)
    assert t.lean_side_rad == math.radians(10)
    assert t.max_lean_rate_rad_s == math.radians(40)
    assert t.twist_rad == math.radians(30)
    assert t.twist_rate_rad_s == math.radians(60)
    assert p.noise.lean_rad == math.radians(0.3)
    assert p.lean_rom_rad == pytest.approx(math.radians(25))
    assert p.sagittal_range_rad == (-math.radians(9), math.radians(16))
    assert p.frontal_range_rad == (-math.radians(10), math.radians(10))
    assert p.twist_range_rad == (-math.radians(30), math.radians(30))
    assert p.max_lean_rate_rad_s == math.radians(40)
    assert p.max_twist_rate_rad_s == math.radians(60)
    assert p.max_torque_nm == 55.0
    assert isinstance(p.mass_kg, float)


def test_optional_keys_default_and_can_be_given() -> None:
    p = profile_from_text(SPEC_EXAMPLE)
    assert p.torso.twist_time_constant_s == 0.25
    assert p.torso.soft_limit_stiffness_nm_per_rad == 3000.0
    assert p.description == ""
    d = _spec_dict()
    d["torso"] |= {"twist_time_constant_s": 0.4, "soft_limit_stiffness_nm_per_rad": 5000}
    d["tau_p_ref_nm"] = 30
    d["description"] = "custom"
    q = parse_profile(d)
    assert q.torso.twist_time_constant_s == 0.4
    assert q.torso.soft_limit_stiffness_nm_per_rad == 5000.0
    assert q.tau_p_ref_nm == 30.0
    assert q.description == "custom"
    assert parse_profile(q.to_dict()) == q


def test_profiles_are_frozen_and_hashable() -> None:
    p = nominal_profile()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.mass_kg = 70.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.torso.max_torque_nm = 1.0  # type: ignore[misc]
    assert hash(p) == hash(parse_profile(p.to_dict()))


# --- derived tau_p_ref ------------------------------------------------------------------------


def test_derived_tau_p_ref_is_the_static_moment_of_full_forward_lean() -> None:
    p = nominal_profile()
    # SPEC §3.1 for the nominal rider: m_R = 40.68 kg, l_R = 0.3245 m.
    expected = 40.68 * 9.81 * 0.3245 * math.sin(p.torso.lean_forward_rad)
    assert p.tau_p_ref_nm == pytest.approx(expected, rel=1e-3)
    assert p.tau_p_ref_nm < p.max_torque_nm
    assert derived_tau_p_ref_nm(60, 1.80, math.radians(22), 70) == pytest.approx(48.51, abs=0.01)


def test_derived_tau_p_ref_is_capped_by_the_torso_torque() -> None:
    d = _spec_dict()
    d["torso"]["max_torque_nm"] = 20  # weaker than the 35 N m of its full forward lean
    p = parse_profile(d)
    assert p.tau_p_ref_nm == 20.0
    assert derived_tau_p_ref_nm(63, 1.70, math.radians(16), 1e3) == pytest.approx(35.4, abs=0.05)


def test_derived_tau_p_ref_grows_with_mass_height_and_lean() -> None:
    base = derived_tau_p_ref_nm(60, 1.8, math.radians(20), 500)
    assert derived_tau_p_ref_nm(80, 1.8, math.radians(20), 500) > base
    assert derived_tau_p_ref_nm(60, 2.0, math.radians(20), 500) > base
    assert derived_tau_p_ref_nm(60, 1.8, math.radians(25), 500) > base


def test_explicit_tau_p_ref_wins() -> None:
    d = _spec_dict()
    d["tau_p_ref_nm"] = 50.0
    assert parse_profile(d).tau_p_ref_nm == 50.0


# --- names and paths --------------------------------------------------------------------------


def test_rider_models_dir_sits_next_to_the_package() -> None:
    d = rider_models_dir()
    assert d.is_dir()
    assert (d.parent / "pure_courses" / "__init__.py").is_file()


def test_name_and_path_resolve_to_the_same_profile(monkeypatch: pytest.MonkeyPatch) -> None:
    by_name = load_profile("mwcu-novice")
    path = rider_models_dir() / "mwcu-novice.yaml"
    assert load_profile(path) == by_name
    assert load_profile(str(path)) == by_name
    assert Path(by_name.source_path).resolve() == path.resolve()
    monkeypatch.chdir(rider_models_dir().parent)
    relative = load_profile("rider_models/mwcu-novice.yaml")
    assert relative == by_name
    assert relative.source_path == "rider_models/mwcu-novice.yaml"


def test_unknown_name_suggests_a_shipped_profile() -> None:
    with pytest.raises(ConfigError) as info:
        load_profile("mwcu-novise")
    assert "file not found" in str(info.value)
    assert "mwcu-novice.yaml" in str(info.value)
    assert info.value.key == ""


def test_spec_batch_spelling_points_to_the_shipped_file() -> None:
    # SPEC §12's example spells it rider_models/mwcu_novice.yaml.
    with pytest.raises(ConfigError, match=r"did you mean '.*mwcu-novice\.yaml'"):
        load_profile(rider_models_dir() / "mwcu_novice.yaml")


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"nope\.yaml: file not found$"):
        load_profile(tmp_path / "nope.yaml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_profile(tmp_path)


# --- refused files ----------------------------------------------------------------------------

# file stem -> (expected ConfigError.key, a fragment the message must contain)
MALFORMED_CASES: dict[str, tuple[str, str]] = {
    "syntax_error": ("", "YAML syntax error: expected ',' or ']', but got '<scalar>' (line 10)"),
    "not_a_mapping": ("", "expected a rider profile mapping"),
    "empty": ("", "the file is empty"),
    "unknown_key_typo": ("torso.lean_foward_deg", "unknown key; did you mean 'lean_forward_deg'?"),
    "unknown_section": ("sensitivity", "did you mean 'sensitivities'?"),
    "duplicate_key": ("torso.lean_side_deg", "duplicate key, first at line 11 (line 12)"),
    "missing_key": (
        "torso.max_torque_nm",
        "missing required key: maximum hip torque |τ_R|, N m (line 8)",
    ),
    "missing_section": ("neuromuscular", "missing required key: PD gains of the hip"),
    "section_not_mapping": ("neuromuscular", "expected a mapping with keys"),
    "wrong_type_string": (
        "mass_kg",
        "expected a number (kg, between 30 and 200), got string '63 kg'",
    ),
    "wrong_type_bool": ("reaction_delay_s", "got string 'yes' (line 16)"),
    "name_not_string": ("name", "expected a non-empty string, got number 42"),
    "bad_group": ("group", "did you mean 'manual_wheelchair_user'?"),
    "bad_experience": (
        "experience",
        "unknown value 'expert'; did you mean 'experienced'? valid values: novice, experienced",
    ),
    "mass_out_of_range": ("mass_kg", "must be between 30 and 200 kg, got 250 (line 6)"),
    "height_in_cm": ("height_m", "must be between 1 and 2.2 m, got 170"),
    "negative_rom": ("torso.lean_backward_deg", "must be between 1 and 90 deg, got -9"),
    "zero_torque": ("torso.max_torque_nm", "must be between 1 and 500 N m, got 0"),
    "delay_too_long": ("reaction_delay_s", "must be between 0 and 2 s"),
    "nu_p_out_of_range": ("sensitivities.nu_p", "must be between 0 and 1, got 1.5"),
    "nu_i_negative": ("sensitivities.nu_i", "must be between 0 and 1 1/s, got -0.1"),
    "cruise_nan": ("cruise_speed_mps", "expected a finite number, got nan (line 18)"),
    "tau_p_ref_above_torque": ("tau_p_ref_nm", "must not exceed torso.max_torque_nm (55 N m)"),
}


def test_every_malformed_file_has_an_expectation() -> None:
    on_disk = {p.stem for p in MALFORMED.glob("*.yaml")}
    assert on_disk == set(MALFORMED_CASES)
    assert len(on_disk) >= 8


@pytest.mark.parametrize("stem", sorted(MALFORMED_CASES))
def test_malformed_file_is_refused_in_one_line(stem: str) -> None:
    key, fragment = MALFORMED_CASES[stem]
    path = MALFORMED / f"{stem}.yaml"
    with pytest.raises(ConfigError) as info:
        load_profile(path)
    err = info.value
    text = str(err)
    assert "\n" not in text
    assert err.file == str(path)
    assert err.key == key
    prefix = f"{path}: {key}: " if key else f"{path}: "
    assert text.startswith(prefix)
    assert fragment in text


def test_malformed_files_differ_from_a_valid_profile_by_their_fault_only() -> None:
    # Each file with its fault is a one-fault variant: the valid twin must load.
    text = (MALFORMED / "zero_torque.yaml").read_text(encoding="utf-8")
    assert profile_from_text(text.replace("max_torque_nm: 0", "max_torque_nm: 55")).name


def test_parse_profile_refuses_non_mappings_and_keys_with_paths() -> None:
    with pytest.raises(ConfigError, match=r"^<string>: expected a rider profile mapping"):
        parse_profile([1, 2])  # type: ignore[arg-type]
    d = _spec_dict()
    d["noise"] = {"lean_deg": 0.3, "twist_deg": 1.0}
    with pytest.raises(ConfigError) as info:
        parse_profile(d, source="x.yaml")
    assert info.value.key == "noise.twist_deg"
    assert str(info.value).startswith(
        "x.yaml: noise.twist_deg: unknown key; valid keys here: lean_deg"
    )


@pytest.mark.parametrize(
    ("path", "value", "ok"),
    [
        (("mass_kg",), 30, True),
        (("mass_kg",), 29.9, False),
        (("mass_kg",), 200, True),
        (("height_m",), 2.2, True),
        (("height_m",), 2.21, False),
        (("reaction_delay_s",), 0, True),
        (("reaction_delay_s",), 2.01, False),
        (("torso", "lean_side_deg"), 0, False),
        (("torso", "twist_rate_deg_s"), -1, False),
        (("neuromuscular", "kd_nm_s_per_rad"), 0, True),
        (("neuromuscular", "kp_nm_per_rad"), 0, False),
        (("sensitivities", "nu_z"), 0, True),
        (("sensitivities", "nu_z"), 1, True),
        (("sensitivities", "nu"), 1.01, False),
        (("noise", "lean_deg"), 0, True),
        (("cruise_speed_mps",), float("inf"), False),
    ],
)
def test_range_edges(path: tuple[str, ...], value: float, ok: bool) -> None:
    d = _spec_dict()
    target = d
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    if ok:
        parse_profile(d)
    else:
        with pytest.raises(ConfigError) as info:
            parse_profile(d)
        assert info.value.key == ".".join(path)


# --- exact round trip for arbitrary angles ----------------------------------------------------

angles = st.floats(min_value=1.0, max_value=90.0, allow_nan=False)  # the range is [1, 90] deg


@given(fwd=angles, back=angles, side=angles, noise=st.floats(0.0, 10.0))
@pytest.mark.slow
def test_round_trip_is_exact_for_any_angle(
    fwd: float, back: float, side: float, noise: float
) -> None:
    d = _spec_dict()
    d["torso"] |= {"lean_forward_deg": fwd, "lean_backward_deg": back, "lean_side_deg": side}
    d["noise"] = {"lean_deg": noise}
    p = parse_profile(d)
    assert parse_profile(p.to_dict()) == p


# --- docs ------------------------------------------------------------------------------------


def test_readme_documents_every_key_and_shipped_profile() -> None:
    readme = (rider_models_dir() / "README.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"^\| `([a-z_.]+)` \|", readme, flags=re.MULTILINE))
    from pydantic import BaseModel

    from pure_courses.config.profile import ProfileFile

    keys = set()
    for name, info in ProfileFile.model_fields.items():
        section = info.annotation
        if isinstance(section, type) and issubclass(section, BaseModel):
            keys |= {f"{name}.{k}" for k in section.model_fields}
        else:
            keys.add(name)
    assert keys <= documented
    for name in list_profiles():
        assert f"| `{name}` |" in readme, name


def test_docstring_examples() -> None:
    result = doctest.testmod(profile_module)
    assert result.attempted > 0
    assert result.failed == 0
