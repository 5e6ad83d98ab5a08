"""The run recording (``--record`` file, JSON) and its simulation settings as pydantic models.

Strict JSON (no NaN or Infinity), finite numbers, rates and counts within ranges that a run can
honour in bounded time (``control_hz``, ``substeps``...), columns of equal length.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Any, ClassVar, Literal

from pydantic import Field, field_validator, model_validator

from pure_courses.config.base import Section, bounded, fault, field, items, number, text

if TYPE_CHECKING:
    from pure_courses.loop.sim import SimConfig

__all__ = ["MAX_TARGETS", "RecordingFile", "SimConfigFile"]

MAX_TARGETS = 2_000_000  # decisions: 600 s at 1 kHz, with room
_STEP = bounded("", 0, 10**12, int)
_LEAN = bounded("rad", -10.0, 10.0)
_SENS = bounded("", 0.0, 1.0)
_INTEGRAL = bounded("s", -1e12, 1e12)
RECORDING_FORMAT = "pure-courses-recording"  # as recording/file.py writes (it imports no pydantic)
RECORDING_FORMAT_VERSION = 1


def _check_scheme(name: str, at: str = "") -> None:
    from pure_courses.control.schemes import SCHEMES

    if name.lower() not in SCHEMES:
        raise fault(f"unknown scheme {name!r}; valid: {', '.join(SCHEMES)}", at)


class PIFile(Section):
    """The inner ball-rate PI loop."""

    enabled: bool = Field(True, strict=True, description="Whether the PI loop runs.")
    proportional_fraction: float = number(
        "", "Share of a one-period prediction error removed at once.", 0.2, ge=0.0, le=1.0
    )
    integral_time_s: float = number("s", "Time constant of the integral, s.", 0.1, ge=1e-3, le=100)
    limit_nm: float = number("N m", "Bound of the PI torque, N m.", 12.0, ge=0.0, le=500.0)


class SensorNoiseFile(Section):
    """Standard deviations of additive white noise per channel (0 = off)."""

    tilt_rad: float = number("rad", "Tilt noise, rad.", 0.0, ge=0.0, le=1.0)
    tilt_rate_rad_s: float = number("rad/s", "Tilt-rate noise, rad/s.", 0.0, ge=0.0, le=10.0)
    ball_rate_rad_s: float = number("rad/s", "Ball-rate noise, rad/s.", 0.0, ge=0.0, le=10.0)
    yaw_rad: float = number("rad", "Yaw noise, rad.", 0.0, ge=0.0, le=1.0)
    yaw_rate_rad_s: float = number("rad/s", "Yaw-rate noise, rad/s.", 0.0, ge=0.0, le=10.0)
    tau_p_nm: float = number("N m", "Interaction-moment noise, N m.", 0.0, ge=0.0, le=100.0)
    torso_yaw_rad: float = number("rad", "Torso-yaw noise, rad.", 0.0, ge=0.0, le=1.0)


class SensorsFile(Section):
    """TES filter and tare settings, and the noise."""

    tes_cutoff_hz: float = number("Hz", "TES low-pass cut-off, Hz.", 10.0, ge=0.1, le=1000.0)
    tare_s: float = number("s", "Tare time at the start, s.", 0.5, ge=0.0, le=10.0)
    noise: SensorNoiseFile = field("Sensor noise.", SensorNoiseFile())


class SimConfigFile(Section):
    """Rates and switches of a run (:class:`~pure_courses.loop.sim.SimConfig`)."""

    control_hz: float = number("Hz", "Control, world and frame rate, Hz.", 200.0, ge=10, le=5000)
    rider_hz: float = number("Hz", "Policy decision rate, Hz.", 100.0, ge=1.0, le=5000.0)
    substeps: int = Field(
        1, strict=True, ge=1, le=100, description="Dynamics sub-steps per control period."
    )
    integrator: Literal["euler", "midpoint", "rk4"] = field("Integration method.", "midpoint")
    fall_tilt_deg: float = number(
        "deg", "A tilt beyond this is a fall, deg.", 25.0, ge=1.0, le=90.0
    )
    friction: bool = Field(True, strict=True, description="Drivetrain friction on or off.")
    clearance_every: int = Field(
        4, strict=True, ge=1, le=10_000, description="Steps between clearance queries."
    )
    pi: PIFile = field("Inner PI loop.", PIFile())
    sensors: SensorsFile = field("Sensors.", SensorsFile())

    def build(self) -> SimConfig:
        """The :class:`~pure_courses.loop.sim.SimConfig` these settings describe."""
        from pure_courses.control.balance import PIConfig
        from pure_courses.control.sensors import SensorConfig, SensorNoise
        from pure_courses.loop.sim import SimConfig

        s = self.sensors
        return SimConfig(
            **self.model_dump(exclude={"pi", "sensors"}),
            pi=PIConfig(**self.pi.model_dump()),
            sensors=SensorConfig(s.tes_cutoff_hz, s.tare_s, SensorNoise(**s.noise.model_dump())),
        )

    @model_validator(mode="after")
    def _whole_multiple(self) -> SimConfigFile:
        n = self.control_hz / self.rider_hz
        if n < 1 or abs(n - round(n)) > 1e-9:
            raise fault(
                f"control_hz ({self.control_hz:g}) must be a whole multiple of rider_hz",
                "rider_hz",
            )
        return self


class SourceFile(Section):
    """Where a recorded course or profile came from, and its text (or its mapping)."""

    WHAT: ClassVar[str] = "a mapping with source, text"
    source: str = text("File the object was read from.", "", max_length=4096)
    text: str = text("The file's text.", "", max_length=2_000_000)
    data: dict[str, Any] | None = field("The YAML mapping, when there was no file.", None)

    @model_validator(mode="after")
    def _text_or_data(self) -> SourceFile:
        if not self.text and self.data is None:
            raise fault("missing (nor is there data)", "text")
        return self


class TargetsFile(Section):
    """The rider's decisions: control step and desired (lean_f, lean_l, twist), rad."""

    step: tuple[_STEP, ...] = Field(
        description="Control-step index of each decision.", max_length=MAX_TARGETS
    )
    lean_f: tuple[_LEAN, ...] = items(
        "Desired sagittal lean, rad.", "numbers (rad)", ..., max_items=MAX_TARGETS
    )
    lean_l: tuple[_LEAN, ...] = items(
        "Desired frontal lean, rad.", "numbers (rad)", ..., max_items=MAX_TARGETS
    )
    twist: tuple[_LEAN, ...] = items(
        "Desired twist, rad.", "numbers (rad)", ..., max_items=MAX_TARGETS
    )

    @field_validator("step", mode="before")
    @classmethod
    def _steps(cls, value: Any) -> Any:
        if isinstance(value, list):
            for i, v in enumerate(value):
                if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                    raise fault("expected a step index >= 0", f"[{i}]")
        return value

    @model_validator(mode="after")
    def _columns(self) -> TargetsFile:
        n = len(self.step)
        for col in ("lean_f", "lean_l", "twist"):
            values = getattr(self, col)
            if len(values) != n:
                raise fault(f"has {len(values)} entries but targets.step has {n}", col)
        if not all(a < b for a, b in itertools.pairwise(self.step)):
            raise fault("step indices must increase", "step")
        return self


class RecordingFile(Section):
    """A recorded run: its rider targets and everything needed to reproduce it."""

    WHAT: ClassVar[str] = "a pure-courses recording (a JSON object)"
    format: str = field(f"Always {RECORDING_FORMAT!r}.")
    format_version: int = Field(description="Format version of the file.", strict=True, ge=1, le=1)
    package_version: str = text("pure-courses version of the recording run.", max_length=100)
    course: SourceFile = field("The course ridden.")
    profile: SourceFile = field("The rider profile.")
    scheme: str = text("Hands-free scheme name.", max_length=100)
    sensitivities: dict[str, _SENS] = field("Sensitivities at the start (0 to 1).")
    seed: int = Field(description="Seed of the run.", strict=True, ge=0, le=2**63 - 1)
    sim_config: SimConfigFile = field("Simulation settings.")
    policy: str = text("Policy that rode (informative).", "", max_length=200)
    rider_every: int = Field(
        description="Control steps per rider decision.", strict=True, ge=1, le=1000
    )
    targets: TargetsFile = field("The decisions.")
    result: dict[str, Any] | None = field("How the recorded run ended.", None)
    sensitivity_changes: tuple[tuple[_STEP, dict[str, _SENS]], ...] = items(
        "Live changes: [step, {name: value}] before that control step.",
        "[step, {name: value}] pairs",
        max_items=100_000,
    )
    scheme_changes: tuple[tuple[_STEP, str, tuple[_INTEGRAL, _INTEGRAL]], ...] = items(
        "Live scheme switches before that control step: [step, scheme, [integral of the "
        "interaction moment in the sagittal, frontal plane, s]] (older files: none).",
        "[step, scheme, [integral, integral]] entries",
        max_items=100_000,
    )

    @model_validator(mode="before")
    @classmethod
    def _a_recording(cls, data: Any) -> Any:
        """Another file is told so before its keys are looked at (runs before Section's)."""
        if not isinstance(data, dict):
            raise fault("not a pure-courses recording (expected an object)")
        if data.get("format") != RECORDING_FORMAT:
            message = f"not a pure-courses recording (expected format {RECORDING_FORMAT!r})"
            raise fault(message, "format")
        return data

    @field_validator("format_version", mode="before")
    @classmethod
    def _version(cls, value: Any) -> Any:
        if value != RECORDING_FORMAT_VERSION or isinstance(value, bool):
            raise fault(
                f"unsupported version {value!r}; this reader knows {RECORDING_FORMAT_VERSION}"
            )
        return value

    @field_validator("scheme", mode="after")
    @classmethod
    def _known_scheme(cls, value: str) -> str:
        _check_scheme(value)
        return value

    @field_validator("scheme_changes", mode="after")
    @classmethod
    def _known_schemes(cls, value: tuple[tuple[Any, ...], ...]) -> tuple[tuple[Any, ...], ...]:
        for i, (step, name, _) in enumerate(value):
            _check_scheme(name, f"[{i}][1]")
            if i and step <= value[i - 1][0]:  # replayed in order: one switch per step
                raise fault("steps must increase from one switch to the next", f"[{i}][0]")
        return value

    @model_validator(mode="after")
    def _rider_every_matches(self) -> RecordingFile:
        every = round(self.sim_config.control_hz / self.sim_config.rider_hz)
        if self.rider_every != every:
            raise fault(
                f"does not match sim_config's rates (control_hz / rider_hz = {every})",
                "rider_every",
            )
        return self
