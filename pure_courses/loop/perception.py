"""What a rider can perceive, handed to the policy at every rider tick (SPEC.md §6.3).

Own pose and speed, the own torso, the course (geometry the rider knows), the indicator colours
and the projected obstacles the rider can see. The sim loop fills one instance in place every
tick; policies read it and must not keep references to its mutable fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pure_courses.course import Course

__all__ = ["Perception", "Policy"]


@dataclass(slots=True)
class Perception:
    """The rider's view of the world at time ``t`` [s]. SI units, world frame unless named."""

    course: Course
    t: float = 0.0
    x: float = 0.0
    y: float = 0.0
    psi: float = 0.0  # heading [rad]
    vx: float = 0.0
    vy: float = 0.0
    v_f: float = 0.0  # body-frame forward speed [m/s]
    v_l: float = 0.0  # body-frame leftward speed [m/s]
    speed: float = 0.0
    psi_dot: float = 0.0
    lean_f: float = 0.0  # own torso lean relative to the seat [rad]
    lean_l: float = 0.0
    twist: float = 0.0
    tilt_f: float = 0.0  # how the seat tilts under the rider [rad]
    tilt_l: float = 0.0
    indicator_red: tuple[bool, ...] = ()
    projected: tuple[tuple[float, float], ...] = ()  # centres of the projected obstacles [m]
    gates_passed: tuple[int, ...] = ()
    extras: dict = field(default_factory=dict)  # keys a policy or front end may add


class Policy:
    """A rider policy: desired lean (sagittal, frontal) and twist [rad] from a :class:`Perception`.

    Subclasses override :meth:`decide`; :meth:`reset` is called at the start of every run (and on
    restart) with the rider profile and a seeded random generator.
    """

    name = ""

    def reset(self, perception: Perception, profile, rng) -> None:
        """Prepare for a new run."""

    def decide(self, p: Perception) -> tuple[float, float, float]:
        raise NotImplementedError
