"""Profiles matter (SPEC §6.1, §6.2): the same scripted rider and scheme, different bodies.

The braking test is ridden once per shipped profile (module-scoped), and the narrowest turn by
every profile, all on HACS3 with each profile's own sensitivities.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pure_courses.body import list_profiles
from pure_courses.policies import make_policy

from ._runs import ride

PROFILES = list_profiles()


@pytest.fixture(scope="module")
def braking():
    # The idealised braking rider (the human model has its own tests: test_human.py).
    return {
        name: ride("braking", make_policy("scripted", braking="ideal"), name) for name in PROFILES
    }


def rom_used_deg(tr) -> float:
    """Sagittal torso range of motion used over the run [deg] (max lean - min lean)."""
    return math.degrees(tr["zeta_f"].max() - tr["zeta_f"].min())


def reaction_time_s(tr, move_deg: float = 0.25) -> float:
    """Time [s] from the rider's first decision to lean to the torso starting to move."""
    i_decide = int(np.argmax(tr["target_f"] != 0.0))
    moved = np.flatnonzero(np.abs(tr["zeta_f"]) > math.radians(move_deg))
    return float(tr["t"][moved[0]] - tr["t"][i_decide])


@pytest.mark.parametrize("name", PROFILES)
def test_every_profile_completes_the_braking_test(braking, name):
    tr = braking[name]
    assert tr.result.reason == "stopped"
    assert tr.infractions() == []
    assert tr["speed"].max() > tr.course.indicators[0].threshold_mps


def test_wheelchair_user_novice_uses_a_smaller_torso_rom_than_able_bodied_novice(braking):
    mwcu, ab = braking["mwcu-novice"], braking["ab-novice"]
    assert rom_used_deg(mwcu) < rom_used_deg(ab) - 5.0
    # Each stays within its own range of motion (the soft limit may give a little).
    for tr in (mwcu, ab):
        lo, hi = tr.profile.sagittal_range_rad
        assert tr["zeta_f"].max() < hi + math.radians(1.0)
        assert tr["zeta_f"].min() > lo - math.radians(1.0)
        # Braking leans back to (near) the end of the range: "as hard as the body allows".
        assert tr["zeta_f"].min() < lo + math.radians(3.0)


@pytest.mark.parametrize("group", ["ab", "mwcu"])
def test_experienced_rider_reacts_sooner_than_novice(braking, group):
    novice = braking[f"{group}-novice"]
    experienced = braking[f"{group}-experienced"]
    t_nov, t_exp = reaction_time_s(novice), reaction_time_s(experienced)
    assert t_exp < t_nov - 0.05
    # The torso moves only after the profile's reaction delay, and soon after it.
    assert t_nov >= novice.profile.reaction_delay_s
    assert t_exp >= experienced.profile.reaction_delay_s
    for tr, t in ((novice, t_nov), (experienced, t_exp)):
        assert t < tr.profile.reaction_delay_s + 0.1


@pytest.mark.parametrize("name", PROFILES)
def test_every_profile_rides_the_extreme_narrow_turn_cleanly(name):
    tr = ride("turn-left-0.6", make_policy("scripted"), name)
    assert tr.result.reason == "goal"
    assert tr.infractions() == []
    assert tr["clearance"].min() > 0.0
