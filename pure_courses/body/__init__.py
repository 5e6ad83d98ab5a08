"""The rider's body: the profile (SPEC.md §6.1) with its limits, the torso layer every policy
goes through (§6.2, :mod:`pure_courses.body.torso`) and the human braking model
(:mod:`pure_courses.body.human`)."""

from pure_courses.body.load import (
    list_profiles,
    load_profile,
    nominal_profile,
    parse_profile,
    profile_from_text,
    rider_models_dir,
)
from pure_courses.body.profile import RiderProfile, derived_tau_p_ref_nm

__all__ = [
    "RiderProfile",
    "derived_tau_p_ref_nm",
    "list_profiles",
    "load_profile",
    "nominal_profile",
    "parse_profile",
    "profile_from_text",
    "rider_models_dir",
]
