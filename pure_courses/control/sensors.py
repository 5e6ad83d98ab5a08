# Compiled with Cython (setup.py's COMPILED), typed by sensors.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# sensors.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""Sensors the controller sees (SPEC.md §4): IMU, encoders, TES load cell, chest IMU.

IMU tilt and rate per plane, ball rate from the encoders, yaw and yaw rate, the TES interaction
moment per plane through a second-order low-pass (Butterworth, 10 Hz default) and tared during the
first 0.5 s while the rider sits upright (the offset is the mean over the second half of that window,
once the filter has settled; nothing is passed on before), and the chest-IMU torso yaw ``zeta_z = psi + delta``.
Each channel has optional Gaussian noise from one seeded generator, so runs are reproducible.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

__all__ = ["Biquad", "SensorConfig", "SensorNoise", "Sensors"]


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of additive white noise per channel (0 = off). SI units."""

    tilt_rad: float = 0.0
    tilt_rate_rad_s: float = 0.0
    ball_rate_rad_s: float = 0.0
    yaw_rad: float = 0.0
    yaw_rate_rad_s: float = 0.0
    tau_p_nm: float = 0.0
    torso_yaw_rad: float = 0.0

    @property
    def any(self) -> bool:
        return any(v > 0.0 for v in vars(self).values())

    @classmethod
    def typical(cls) -> SensorNoise:
        """Noise of the order of consumer IMUs, encoders and a load-cell seat."""
        return cls(
            tilt_rad=math.radians(0.05),
            tilt_rate_rad_s=math.radians(0.3),
            ball_rate_rad_s=0.02,
            yaw_rad=math.radians(0.1),
            yaw_rate_rad_s=math.radians(0.3),
            tau_p_nm=0.3,
            torso_yaw_rad=math.radians(0.3),
        )


@dataclass(frozen=True)
class SensorConfig:
    """TES filter and tare settings, and the noise."""

    tes_cutoff_hz: float = 10.0
    tare_s: float = 0.5
    noise: SensorNoise = field(default_factory=SensorNoise)


class Biquad:
    """Second-order Butterworth low-pass by the bilinear transform (pre-warped), on floats."""

    __slots__ = ("a1", "a2", "b0", "b1", "b2", "x1", "x2", "y1", "y2")

    def __init__(self, cutoff_hz: float, dt: float):
        k = math.tan(math.pi * cutoff_hz * dt)
        q = 1.0 / math.sqrt(2.0)
        norm = 1.0 / (1.0 + k / q + k * k)
        self.b0 = k * k * norm
        self.b1 = 2.0 * self.b0
        self.b2 = self.b0
        self.a1 = 2.0 * (k * k - 1.0) * norm
        self.a2 = (1.0 - k / q + k * k) * norm
        self.x1 = self.x2 = self.y1 = self.y2 = 0.0

    def __call__(self, x: float) -> float:
        y = (
            self.b0 * x
            + self.b1 * self.x1
            + self.b2 * self.x2
            - self.a1 * self.y1
            - self.a2 * self.y2
        )
        self.x2, self.x1 = self.x1, x
        self.y2, self.y1 = self.y1, y
        return y

    def reset(self) -> None:
        self.x1 = self.x2 = self.y1 = self.y2 = 0.0


class Sensors:
    """Sample the true state into the readings the controller uses (attributes, SI units)."""

    __slots__ = (
        "_gauss",
        "_noise",
        "_on",
        "_tare_n",
        "_tare_sum_f",
        "_tare_sum_l",
        "_tes_f",
        "_tes_l",
        "config",
        "dt",
        "phi_dot_f",
        "phi_dot_l",
        "psi",
        "psi_dot",
        "tare_f",
        "tare_l",
        "tared",
        "tau_p_f",
        "tau_p_l",
        "theta_dot_f",
        "theta_dot_l",
        "theta_f",
        "theta_l",
        "torso_yaw",
    )

    def __init__(self, config: SensorConfig, dt: float, seed: int = 0):
        self.config = config
        self.dt = dt
        self._noise = config.noise
        self._on = config.noise.any
        self._gauss = random.Random(seed).gauss
        self._tes_f = Biquad(config.tes_cutoff_hz, dt)
        self._tes_l = Biquad(config.tes_cutoff_hz, dt)
        self.reset()

    def reset(self) -> None:
        self._tes_f.reset()
        self._tes_l.reset()
        self._tare_n = 0
        self._tare_sum_f = self._tare_sum_l = 0.0
        self.tare_f = self.tare_l = 0.0
        self.tared = self.config.tare_s <= 0.0
        self.theta_f = self.theta_dot_f = self.phi_dot_f = 0.0
        self.theta_l = self.theta_dot_l = self.phi_dot_l = 0.0
        self.psi = self.psi_dot = self.torso_yaw = 0.0
        self.tau_p_f = self.tau_p_l = 0.0

    def read(
        self,
        t: float,
        x_f: tuple[float, ...],
        x_l: tuple[float, ...],
        psi: float,
        psi_dot: float,
        delta: float,
        tau_p_f: float,
        tau_p_l: float,
    ) -> None:
        """Sample at time ``t`` [s]: plane states ``x = [phi, theta, zeta, phi_dot, theta_dot,
        zeta_dot]``, yaw, twist ``delta`` and the true interaction moments [N m]."""
        if self._on:
            n, g = self._noise, self._gauss
            self.theta_f = x_f[1] + g(0.0, n.tilt_rad)
            self.theta_dot_f = x_f[4] + g(0.0, n.tilt_rate_rad_s)
            self.phi_dot_f = x_f[3] + g(0.0, n.ball_rate_rad_s)
            self.theta_l = x_l[1] + g(0.0, n.tilt_rad)
            self.theta_dot_l = x_l[4] + g(0.0, n.tilt_rate_rad_s)
            self.phi_dot_l = x_l[3] + g(0.0, n.ball_rate_rad_s)
            self.psi = psi + g(0.0, n.yaw_rad)
            self.psi_dot = psi_dot + g(0.0, n.yaw_rate_rad_s)
            self.torso_yaw = psi + delta + g(0.0, n.torso_yaw_rad)
            tau_p_f += g(0.0, n.tau_p_nm)
            tau_p_l += g(0.0, n.tau_p_nm)
        else:
            self.theta_f, self.theta_dot_f, self.phi_dot_f = x_f[1], x_f[4], x_f[3]
            self.theta_l, self.theta_dot_l, self.phi_dot_l = x_l[1], x_l[4], x_l[3]
            self.psi, self.psi_dot, self.torso_yaw = psi, psi_dot, psi + delta
        raw_f: float = self._tes_f(tau_p_f)
        raw_l: float = self._tes_l(tau_p_l)
        if not self.tared:
            if t >= 0.5 * self.config.tare_s:  # average once the filter has settled
                self._tare_n += 1
                self._tare_sum_f += raw_f
                self._tare_sum_l += raw_l
            self.tau_p_f = self.tau_p_l = 0.0
            if t + 0.5 * self.dt >= self.config.tare_s:
                if self._tare_n == 0:  # a tare shorter than half a step: this sample is it
                    self._tare_n = 1
                    self._tare_sum_f, self._tare_sum_l = raw_f, raw_l
                self.tare_f = self._tare_sum_f / self._tare_n
                self.tare_l = self._tare_sum_l / self._tare_n
                self.tared = True
            return
        self.tau_p_f = raw_f - self.tare_f
        self.tau_p_l = raw_l - self.tare_l
