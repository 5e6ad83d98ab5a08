# Compiled with Cython (setup.py's COMPILED), typed by spin.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# spin.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""Torso-twist spin control (SPEC.md §5.3).

``tau_z = nu_z (k1z (zeta_z - psi) + k2z (0 - psi_dot))`` with ``zeta_z`` the chest-IMU torso yaw,
so a held twist ``delta = zeta_z - psi`` gives a steady yaw rate of its sign, and ``delta = 0``
stops the spin. ``k1z, k2z`` come from the yaw LQR (:func:`pure_courses.control.lqr.design_yaw`).
"""

from __future__ import annotations

from pure_courses.control.lqr import YawDesign
from pure_courses.errors import PureCoursesError

__all__ = ["SpinControl"]


class SpinControl:
    """Spin law with its sensitivity ``nu_z`` in [0, 1]."""

    __slots__ = ("design", "nu_z", "tau_z")

    def __init__(self, design: YawDesign, nu_z: float = 1.0):
        self.design = design
        self.nu_z = 0.0
        self.set_nu_z(nu_z)
        self.tau_z = 0.0

    def set_nu_z(self, nu_z: float) -> None:
        if not 0.0 <= nu_z <= 1.0:
            raise PureCoursesError(f"nu_z must be in [0, 1], got {nu_z!r}")
        self.nu_z = float(nu_z)

    def update(self, torso_yaw: float, psi: float, psi_dot: float) -> float:
        d = self.design
        self.tau_z = self.nu_z * (d.k1z * (torso_yaw - psi) - d.k2z * psi_dot)
        return self.tau_z
