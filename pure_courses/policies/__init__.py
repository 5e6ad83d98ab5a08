"""What a rider decides: policies registered by name (:mod:`pure_courses.policies.registry`).

The shipped ones: ``scripted`` (route-following feedback rider), ``keyboard`` (held keys),
``timeline`` (targets over time) and ``replay`` (:mod:`pure_courses.recording.replay`). A policy
reads a :class:`~pure_courses.loop.perception.Perception` and returns desired lean and twist.
"""

from pure_courses.loop.perception import Perception, Policy
from pure_courses.policies.registry import POLICIES, make_policy, policy_names, register_policy

__all__ = ["POLICIES", "Perception", "Policy", "make_policy", "policy_names", "register_policy"]
