"""Hands-free translation schemes, registered by name (SPEC.md §5.2).

Each scheme turns the normalised interaction moment ``tau_tilde = clip(tau_p / tau_p_ref, -1, 1)``
and the measured ball rate into the two terms of the outer balance law: the speed gain ``k3_hat``
and the commanded ball rate ``phi_dot_c``::

    baseline  k3_hat = k3                       phi_dot_c = 0
    hics1     k3_hat = nu k3                    phi_dot_c = 0
    hics2     k3_hat = nu (phi_dot/phi_dot_max) k3   (signed, as published)
    hacs1     k3_hat = k3                       phi_dot_c = phi_dot_max nu_p tau_tilde
    hacs2     k3_hat = k3                       phi_dot_c = phi_dot_max nu_i int(tau_tilde) dt
    hacs3     k3_hat = k3                       phi_dot_c = phi_dot_max (nu_p tau_tilde + nu_i int)

HICS2 is kept exactly as published: rolling backward, its speed term turns into positive feedback;
scoring reveals it, nothing here "fixes" it. The integral of HACS2/3 is clamped so that
``|phi_dot_c| <= phi_dot_max`` with anti-windup (it stops integrating outward at the clamp).
Sensitivities are in [0, 1] (``nu_i`` in 1/s).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import ClassVar

from pure_courses.errors import PureCoursesError

__all__ = [
    "SCHEMES",
    "Scheme",
    "SchemeError",
    "make_scheme",
    "register_scheme",
    "run_sensitivities",
    "scheme_class",
    "scheme_from_values",
    "scheme_names",
]

SCHEMES: dict[str, type[Scheme]] = {}

SENSITIVITY_NAMES = ("nu", "nu_p", "nu_i")


class SchemeError(PureCoursesError, ValueError):
    """Unknown scheme, unknown sensitivity, or a sensitivity outside [0, 1]."""


def register_scheme(name: str) -> Callable[[type[Scheme]], type[Scheme]]:
    """Class decorator: make a scheme selectable by ``name`` in YAML, the CLI and batch specs."""

    def deco(cls: type[Scheme]) -> type[Scheme]:
        cls.name = name
        SCHEMES[name] = cls
        return cls

    return deco


def scheme_names() -> list[str]:
    """Registered scheme names, in registration order."""
    return list(SCHEMES)


@dataclass
class Scheme:
    """A hands-free scheme for one plane. Holds its sensitivities and its own integral state.

    ``phi_dot_max`` [rad/s] is the ball rate at full command (17.6 rad/s ≙ 2 m/s).
    """

    nu: float = 1.0
    nu_p: float = 0.0
    nu_i: float = 0.0
    phi_dot_max: float = 17.6
    integral: float = 0.0  # int(tau_tilde) dt [s], HACS2/3 only

    name: ClassVar[str] = ""
    uses: ClassVar[tuple[str, ...]] = ()

    def law(self, tau_tilde: float, phi_dot: float, k3: float, dt: float) -> tuple[float, float]:
        """Return ``(k3_hat, phi_dot_c)`` and advance the scheme's state by ``dt`` [s]."""
        raise NotImplementedError

    def sensitivities(self) -> dict[str, float]:
        """The sensitivities this scheme uses, by name."""
        return {k: getattr(self, k) for k in self.uses}

    def reset(self) -> None:
        self.integral = 0.0

    def copy(self) -> Scheme:
        """An independent copy (for the other plane), with the integral reset."""
        return replace(self, integral=0.0)

    def _integrate(self, tau_tilde: float, dt: float, proportional: float) -> float:
        """Integrate tau_tilde with clamp and anti-windup; return phi_dot_c."""
        cap: float = self.phi_dot_max
        nu_i: float = self.nu_i
        integral: float = self.integral
        new: float = integral + tau_tilde * dt
        cmd: float = cap * (proportional + nu_i * new)
        if abs(cmd) <= cap or abs(new) < abs(integral):
            integral = self.integral = new
        cmd = cap * (proportional + nu_i * integral)
        return cap if cmd > cap else (-cap if cmd < -cap else cmd)


@register_scheme("baseline")
class Baseline(Scheme):
    """Plain LQR-PI balance: the device resists speed (no hands-free term)."""

    def law(self, tau_tilde, phi_dot, k3, dt):
        return k3, 0.0


@register_scheme("hics1")
class HICS1(Scheme):
    """Impedance: the speed gain scaled by ``nu`` (``nu = 1`` is the baseline)."""

    uses = ("nu",)

    def law(self, tau_tilde, phi_dot, k3, dt):
        return self.nu * k3, 0.0


@register_scheme("hics2")
class HICS2(Scheme):
    """Impedance scaled by the signed normalised ball rate (published form)."""

    uses = ("nu",)

    def law(self, tau_tilde, phi_dot, k3, dt):
        return self.nu * (phi_dot / self.phi_dot_max) * k3, 0.0


@register_scheme("hacs1")
class HACS1(Scheme):
    """Admittance, proportional: the interaction moment commands a ball rate."""

    uses = ("nu_p",)

    def law(self, tau_tilde, phi_dot, k3, dt):
        return k3, self.phi_dot_max * self.nu_p * tau_tilde


@register_scheme("hacs2")
class HACS2(Scheme):
    """Admittance, integral: the interaction moment commands a ball-rate change."""

    uses = ("nu_i",)

    def law(self, tau_tilde, phi_dot, k3, dt):
        return k3, self._integrate(tau_tilde, dt, 0.0)


@register_scheme("hacs3")
class HACS3(Scheme):
    """Admittance, proportional + integral."""

    uses = ("nu_p", "nu_i")

    def law(self, tau_tilde, phi_dot, k3, dt):
        return k3, self._integrate(tau_tilde, dt, self.nu_p * tau_tilde)


def scheme_class(name: str) -> type[Scheme]:
    """The registered scheme ``name`` (case-insensitive), or a :class:`SchemeError` naming the
    valid ones."""
    cls = SCHEMES.get(name.lower())
    if cls is None:
        raise SchemeError(f"unknown scheme {name!r}; valid: {', '.join(SCHEMES)}")
    return cls


def run_sensitivities(name: str) -> tuple[str, ...]:
    """The sensitivities a run with scheme ``name`` takes: the scheme's own, then ``nu_z``."""
    return (*scheme_class(name).uses, "nu_z")


def make_scheme(name: str, phi_dot_max: float = 17.6, **sensitivities: float) -> Scheme:
    """Build a scheme by name with its sensitivities, validated to [0, 1].

    Sensitivities the scheme does not use are refused, so a typo cannot pass silently; use
    :func:`scheme_from_values` to pick the relevant ones out of a full set (a rider profile's).

    Examples
    --------
    >>> make_scheme("hacs3", nu_p=0.6, nu_i=0.1).sensitivities()
    {'nu_p': 0.6, 'nu_i': 0.1}
    """
    cls = scheme_class(name)
    for key, value in sensitivities.items():
        if key not in cls.uses:
            uses = ", ".join(cls.uses) or "none"
            raise SchemeError(f"scheme {cls.name!r} has no sensitivity {key!r} (it uses: {uses})")
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 1.0:
            raise SchemeError(f"{cls.name}: {key} must be a number in [0, 1], got {value!r}")
    defaults = {"nu": 1.0, "nu_p": 0.0, "nu_i": 0.0}
    defaults.update({k: float(v) for k, v in sensitivities.items()})
    return cls(phi_dot_max=phi_dot_max, **defaults)


def scheme_from_values(
    name: str, values: dict[str, float], phi_dot_max: float = 17.6, **overrides: float | None
) -> Scheme:
    """Build ``name`` taking the sensitivities it uses from ``values``, then from ``overrides``
    (``None`` overrides are ignored)."""
    cls = scheme_class(name)
    chosen = {k: values[k] for k in cls.uses if k in values}
    chosen.update({k: v for k, v in overrides.items() if v is not None and k in cls.uses})
    return make_scheme(name, phi_dot_max=phi_dot_max, **chosen)
