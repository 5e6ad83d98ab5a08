"""Rider: profiles (SPEC.md §6.1), what a rider perceives, and policies registered by name.

The torso layer (§6.2) is :mod:`pure_courses.rider.torso`."""

from pure_courses.rider.perception import Perception, Policy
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
from pure_courses.rider.registry import POLICIES, make_policy, policy_names, register_policy

__all__ = [
    "POLICIES",
    "Perception",
    "Policy",
    "RiderProfile",
    "derived_tau_p_ref_nm",
    "list_profiles",
    "load_profile",
    "make_policy",
    "nominal_profile",
    "parse_profile",
    "policy_names",
    "profile_from_text",
    "register_policy",
    "rider_models_dir",
]
