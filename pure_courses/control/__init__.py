"""Balance and hands-free control (SPEC.md §4–§5): LQR design, LQR-PI cascade, schemes, spin,
sensors. Imports nothing of pygame, rerun or pymunk."""

from pure_courses.control.balance import BalancePlane, PIConfig
from pure_courses.control.lqr import (
    CONTROL_DT_S,
    BalanceDesign,
    BalanceWeights,
    YawDesign,
    YawWeights,
    design_balance,
    design_yaw,
    nominal_designs,
)
from pure_courses.control.schemes import (
    SCHEMES,
    Scheme,
    SchemeError,
    make_scheme,
    register_scheme,
    scheme_from_values,
    scheme_names,
)
from pure_courses.control.sensors import SensorConfig, SensorNoise, Sensors
from pure_courses.control.spin import SpinControl

__all__ = [
    "CONTROL_DT_S",
    "SCHEMES",
    "BalanceDesign",
    "BalancePlane",
    "BalanceWeights",
    "PIConfig",
    "Scheme",
    "SchemeError",
    "SensorConfig",
    "SensorNoise",
    "Sensors",
    "SpinControl",
    "YawDesign",
    "YawWeights",
    "design_balance",
    "design_yaw",
    "make_scheme",
    "nominal_designs",
    "register_scheme",
    "scheme_from_values",
    "scheme_names",
]
