"""Shared helpers for rider tests: ride a course and keep compact traces of the frames."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pure_courses.body import RiderProfile, load_profile
from pure_courses.course import Course, load_course
from pure_courses.loop.perception import Policy
from pure_courses.loop.sim import RunResult, Simulation
from pure_courses.paths import courses_dir

INFRACTION_EVENTS = ("tape_enter", "wall_contact", "projected_hit")


def shipped_course(name: str) -> Course:
    return load_course(courses_dir() / f"{name}.yaml")


@dataclass
class Trace:
    """Arrays over the frames of one run (one row per 5 ms step)."""

    course: Course
    profile: RiderProfile
    result: RunResult
    columns: dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def kinds(self) -> list[str]:
        return [e.kind for e in self.result.events]

    def infractions(self) -> list[str]:
        """Every infraction of the run: tape, walls, projected hits, falls, timeouts, gates
        missed or passed out of order."""
        out = [f"{e.kind}@{e.t:.2f}s" for e in self.result.events if e.kind in INFRACTION_EVENTS]
        if self.result.reason in ("fall", "timeout"):
            out.append(self.result.reason)
        gates = list(range(len(self.course.checkpoints)))
        if list(self.result.gates_passed) != gates:
            out.append(f"gates {self.result.gates_passed} != {gates}")
        return out


class _Collect:
    def __init__(self):
        self.rows = []

    def on_frame(self, f) -> None:
        self.rows.append(
            (
                f.t,
                f.x,
                f.y,
                f.psi,
                f.speed,
                f.plane_f[3],
                f.plane_l[3],
                f.plane_f[1],
                f.plane_l[1],
                f.plane_f[2],
                f.plane_l[2],
                f.twist,
                f.target[0],
                f.target[1],
                f.target[2],
                float(any(f.indicator_red)),
                f.clearance,
                f.projected[0][0] if f.projected else np.nan,
                f.projected[0][1] if f.projected else np.nan,
            )
        )


COLUMNS = (
    "t x y psi speed phi_dot_f phi_dot_l theta_f theta_l zeta_f zeta_l twist"
    " target_f target_l target_twist red clearance ob_x ob_y"
).split()


def ride(
    course: Course | str,
    policy: Policy,
    profile: RiderProfile | str = "nominal",
    scheme: str = "hacs3",
    seed: int = 0,
    max_time: float | None = None,
) -> Trace:
    """Run ``policy`` on ``course`` and return its :class:`Trace`."""
    if isinstance(course, str):
        course = shipped_course(course)
    if isinstance(profile, str):
        profile = load_profile(profile)
    sim = Simulation(course, profile, policy, scheme, seed=seed)
    obs = _Collect()
    sim.add_observer(obs)
    result = sim.run(max_time=max_time)
    arr = np.array(obs.rows)
    return Trace(course, profile, result, {n: arr[:, i] for i, n in enumerate(COLUMNS)})
