"""Rider: profiles (SPEC.md §6.1); the torso layer and policies live in sibling modules."""

from pure_courses.rider.profile import (
    RiderProfile,
    derived_tau_p_ref_nm,
    list_profiles,
    load_profile,
    nominal_profile,
    parse_profile,
    profile_from_text,
    rider_models_dir,
)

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
