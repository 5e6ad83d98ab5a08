"""Switching the hands-free scheme of a running closed loop (practice mode's C key, replays).

Only the scheme's own state moves: the balance loop (the LQR-PI integral against friction, its
reference model), the torso, the sensors and spin control keep theirs. The switch is bumpless in
the commanded ball rate where the new scheme can make it so: a scheme with a ``tau_tilde``
integral (HACS2/3) starts it at the value that keeps ``phi_dot_c`` where the old scheme last left
it, for the last measured ``tau_tilde``, so the device neither lurches nor brakes at the switch;
a scheme without one (baseline, HICS1/2, HACS1) follows its own law from the next step — it has no
state that could carry the old command.

The sensitivities of the new scheme: those it shares with the old scheme keep their current
values, the others come from ``remembered`` (values seen earlier in the session), then from the
rider profile's defaults.

This module is deliberately outside the compiled closed loop: it only swaps the planes' scheme
objects between two control periods.
"""

from __future__ import annotations

from typing import Any

from pure_courses.control.schemes import scheme_class, scheme_from_values

__all__ = ["switch_scheme"]


def _bumpless_integral(scheme: Any, phi_dot_c: float, tau_tilde: float) -> float:
    """The integral that makes ``scheme`` command ``phi_dot_c`` for ``tau_tilde`` (0 when it
    has no integral or ``nu_i = 0``)."""
    if "nu_i" not in scheme.uses or scheme.nu_i <= 0.0:
        return 0.0
    cap = scheme.phi_dot_max
    proportional = scheme.nu_p * tau_tilde if "nu_p" in scheme.uses else 0.0
    target = max(-cap, min(cap, phi_dot_c))
    return (target / cap - proportional) / scheme.nu_i


def switch_scheme(loop: Any, name: str, remembered: dict[str, float] | None = None) -> None:
    """Put the :class:`~pure_courses.loop.closed_loop.ClosedLoop` ``loop`` under scheme ``name`` from
    its next control period (see the module docstring for what carries over).

    Raises
    ------
    SchemeError
        For an unknown scheme name.
    """
    cls = scheme_class(name)
    values = dict(vars(loop.profile.sensitivities))
    values.update(remembered or {})
    values.update(loop.plane_f.scheme.sensitivities())
    values.pop("nu_z", None)
    phi_dot_max = loop.plane_f.scheme.phi_dot_max
    ref = loop.tau_p_ref
    for plane, tau_p in (
        (loop.plane_f, loop.sensors.tau_p_f),
        (loop.plane_l, loop.sensors.tau_p_l),
    ):
        scheme = scheme_from_values(cls.name, values, phi_dot_max=phi_dot_max)
        tau_tilde = max(-1.0, min(1.0, tau_p / ref))  # the last reading, as the loop clips it
        scheme.integral = _bumpless_integral(scheme, plane.phi_dot_c, tau_tilde)
        plane.scheme = scheme
