# Compiled with Cython (setup.py's COMPILED), typed by sim.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# sim.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""The fixed-step simulation loop (SPEC.md §9).

One loop composes the rider policy, the closed loop (torso, sensors, controller, motors,
dynamics) and the pymunk world, and emits a :class:`Frame` per step to the observers registered on
it (scoring, telemetry, the renderer, the input recorder). The loop imports none of them.

Rates (HighwayEnv-style, named with units)::

    control_hz  = 200   # [Hz] controller, world and frames (dt = 5 ms)
    rider_hz    = 100   # [Hz] policy decisions (held between ticks)
    substeps    = 1     # dynamics sub-steps (explicit midpoint) per control period

Within a step: the policy decides (on rider ticks) from what the rider perceives; the world moves
the device at the dynamics' velocity, resolves contacts and reports events; the closed loop then
advances one period with the wall force of that world step; the device position is taken from
pymunk (the wall stops it, and the returned force stops the ball). A run ends on the goal (or, on
the braking test, at rest after the light turned red), a fall (tilt beyond 25°), the time limit,
or a request. Runs are deterministic for a seed.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

from pure_courses.body.profile import RiderProfile
from pure_courses.control.balance import PIConfig
from pure_courses.control.schemes import Scheme
from pure_courses.control.sensors import SensorConfig
from pure_courses.course import Course
from pure_courses.loop.closed_loop import ClosedLoop, LoopConfig
from pure_courses.loop.perception import Perception, Policy
from pure_courses.world import Event, World

__all__ = ["Frame", "RunResult", "SimConfig", "Simulation"]


@dataclass(frozen=True)
class SimConfig:
    """Rates and switches of a run."""

    control_hz: float = 200.0  # [Hz] control, world, frames
    rider_hz: float = 100.0  # [Hz] policy decisions
    substeps: int = 1  # dynamics sub-steps per control period
    integrator: str = "midpoint"
    fall_tilt_deg: float = 25.0  # a tilt beyond this is a fall
    friction: bool = True
    clearance_every: int = 4  # steps between clearance queries (50 Hz at 200 Hz)
    pi: PIConfig = field(default_factory=PIConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)

    @property
    def dt(self) -> float:
        return 1.0 / self.control_hz

    @property
    def rider_every(self) -> int:
        n = self.control_hz / self.rider_hz
        if abs(n - round(n)) > 1e-9 or n < 1:
            raise ValueError("control_hz must be a whole multiple of rider_hz")
        return round(n)


@dataclass(slots=True)
class Frame:
    """Everything about one step, for observers. SI units; world frame unless named ``_f``/``_l``.

    ``plane_f``/``plane_l`` are ``[phi, theta, zeta, phi_dot, theta_dot, zeta_dot]`` of the
    sagittal and frontal planes; ``target`` the policy's desired ``(lean_f, lean_l, twist)``;
    ``tau`` the applied planar torques ``(tau_f, tau_l, tau_z)``; ``tau_p`` the measured
    (filtered, tared) interaction moments; ``f_wall`` the wall force in the body frame.
    """

    step: int
    t: float
    x: float
    y: float
    psi: float
    vx: float
    vy: float
    speed: float
    speed_cmd: float
    psi_dot: float
    plane_f: tuple[float, ...]
    plane_l: tuple[float, ...]
    twist: float
    target: tuple[float, float, float]
    tau_R: tuple[float, float]
    tau_p: tuple[float, float]
    tau: tuple[float, float, float]
    motors: tuple[float, float, float]
    f_wall: tuple[float, float]
    in_contact: bool
    clearance: float
    indicator_red: tuple[bool, ...]
    projected: tuple[tuple[float, float], ...]
    events: tuple[Event, ...]


@dataclass
class RunResult:
    """How a run ended."""

    reason: str  # goal | stopped | fall | timeout | request
    t: float
    steps: int
    x: float
    y: float
    events: list[Event]
    gates_passed: list[int]

    @property
    def completed(self) -> bool:
        return self.reason in ("goal", "stopped")


class Simulation:
    """A rider on PURE on a course.

    Parameters
    ----------
    course : Course
    profile : RiderProfile
    policy : Policy
        Decides the desired lean and twist at ``rider_hz``.
    scheme : str or Scheme
        Hands-free scheme (default HACS3) with the profile's sensitivities unless overridden.
    sensitivities : dict, optional
        Overrides of ``nu``, ``nu_p``, ``nu_i``, ``nu_z``.
    seed : int
        Seeds sensor noise and the policy's random generator.

    Examples
    --------
    >>> from pure_courses.course import load_course
    >>> from pure_courses.paths import courses_dir
    >>> from pure_courses.body import nominal_profile
    >>> from pure_courses.policies.timeline import TimelinePolicy
    >>> sim = Simulation(load_course(courses_dir() / "hallway-forward.yaml"), nominal_profile(),
    ...                  TimelinePolicy([(0.0, 0.0, 0.0, 0.0)]))
    >>> result = sim.run(max_time=1.0)
    >>> result.reason, round(result.t, 3)
    ('request', 1.0)
    """

    def __init__(
        self,
        course: Course,
        profile: RiderProfile,
        policy: Policy,
        scheme: str | Scheme = "hacs3",
        sensitivities: dict[str, float | None] | None = None,
        seed: int = 0,
        config: SimConfig | None = None,
    ):
        self.config = cfg = config or SimConfig()
        self.course = course
        self.profile = profile
        self.policy = policy
        self.seed = int(seed)
        loop_cfg = LoopConfig(
            dt=cfg.dt,
            substeps=cfg.substeps,
            integrator=cfg.integrator,
            friction=cfg.friction,
            pi=cfg.pi,
            sensors=cfg.sensors,
        )
        self.loop = ClosedLoop(profile, scheme, sensitivities, loop_cfg, seed=self.seed)
        self.loop.track_position = False  # pymunk owns the position
        # The pymunk body carries the ball's effective mass for a push at the shroud, so the
        # impulse that stops it is the one that stops the ball in the planar dynamics.
        m_eff = self.loop.model.wall_effective_mass()
        self.world = World(course, self.loop.params.footprint_radius_m, m_eff, cfg.dt)
        self._fall = math.radians(cfg.fall_tilt_deg)
        goal = course.goal if course.finish == "goal" else None
        self._goal = None if goal is None else (*goal.center, goal.radius * goal.radius)
        self._time_limit = course.time_limit_s - 1e-9
        self._indicators = bool(course.indicators)
        self._clearance_every = cfg.clearance_every
        self._rider_every = cfg.rider_every
        self.observers: list[object] = []
        self._frame_obs: list = []
        self._pre_step: list = []  # observers' before_step(sim), called at the start of a step
        self.perception = Perception(course=course)
        self.reset()

    # ------------------------------------------------------------------ observers
    def add_observer(self, observer: object) -> None:
        """Register an observer: any object with some of ``on_start(sim)``, ``on_frame(frame)``,
        ``on_end(sim, result)`` and ``before_step(sim)`` (called before each step, e.g. to see
        or apply sensitivity changes made between steps)."""
        self.observers.append(observer)
        if hasattr(observer, "on_frame"):
            self._frame_obs.append(observer.on_frame)
        if hasattr(observer, "before_step"):
            self._pre_step.append(observer.before_step)

    def notify(self, name: str, *args) -> None:
        """Call ``name(*args)`` on every observer that has it (``on_start``, ``on_end``...);
        front ends that step the simulation themselves use it to open and close attempts."""
        for ob in self.observers:
            fn = getattr(ob, name, None)
            if fn is not None:
                fn(*args)

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Back to the start pose at t = 0 (restart); the policy is reset too."""
        start = self.course.start
        self.loop.reset(start.x, start.y, start.heading_rad)
        self.world.reset()
        self.step_index = 0
        self.t = 0.0
        self.target = (0.0, 0.0, 0.0)
        self._v = (0.0, 0.0)  # device velocity at the start of the next period [m/s, world]
        self.clearance = self.world.clearance()
        self.events: list[Event] = []
        self.result: RunResult | None = None
        self._stop_requested = False
        self._update_perception()
        self.policy.reset(self.perception, self.profile, random.Random(self.seed * 7919 + 1))

    def request_stop(self) -> None:
        """End the run after the current step (reason ``request``)."""
        self._stop_requested = True

    def _update_perception(self) -> None:
        p, lp, w = self.perception, self.loop, self.world
        p.t = self.t
        p.x, p.y = w.pos
        p.psi = lp.psi
        p.vx, p.vy = lp.velocity_world()
        p.v_f, p.v_l = lp.r * lp.x_f[3], lp.r * lp.x_l[3]
        p.speed = lp.speed
        p.psi_dot = lp.psi_dot
        p.lean_f, p.lean_l, p.twist = lp.x_f[2], lp.x_l[2], lp.torso.delta
        p.tilt_f, p.tilt_l = lp.x_f[1], lp.x_l[1]
        p.indicator_red = w.indicator_red
        p.projected = w.projected_positions
        p.gates_passed = tuple(w.gates_passed)

    # ------------------------------------------------------------------ stepping
    def step(self) -> Frame | None:
        """Advance one control period; returns the frame (``None`` when nobody observes)."""
        lp, w = self.loop, self.world
        for fn in self._pre_step:
            fn(self)
        if self.step_index % self._rider_every == 0:
            self._update_perception()
            self.target = self.policy.decide(self.perception)
        lean_f, lean_l, twist = self.target
        # World first, at the velocity the period starts with: the wall's impulse for this period
        # then acts on the dynamics over the same period (no double counting one step later).
        events = w.step(*self._v)
        if w.in_contact_now:
            fx, fy = w.force
            c, s = math.cos(lp.psi), math.sin(lp.psi)
            nx, ny = w.wall_normal
            normal = (c * nx + s * ny, -s * nx + c * ny)
            lp.step(lean_f, lean_l, twist, c * fx + s * fy, -s * fx + c * fy, wall_normal=normal)
        else:
            lp.step(lean_f, lean_l, twist)
        lp.pos_x, lp.pos_y = w.pos
        self._v = vx, vy = lp.velocity_world()
        speed = lp.r * math.hypot(lp.x_f[3], lp.x_l[3])
        if self._indicators:
            w.update_indicators(speed)
        self.step_index += 1
        self.t = w.t
        if self._frame_obs and self.step_index % self._clearance_every == 0:
            self.clearance = w.clearance()  # only frames carry it: no observer, no query
        end = self._end_reason()
        if end is not None:
            events = [*events, Event(self.t, end, lp.pos_x, lp.pos_y)]
        if events:
            self.events.extend(events)
        frame = self._frame(vx, vy, speed, events) if self._frame_obs else None
        if frame is not None:
            for fn in self._frame_obs:
                fn(frame)
        if end is not None:
            self.result = RunResult(
                end, self.t, self.step_index, lp.pos_x, lp.pos_y, self.events, list(w.gates_passed)
            )
        return frame

    def _end_reason(self) -> str | None:
        lp, course = self.loop, self.course
        fall: float = self._fall
        if abs(lp.x_f[1]) > fall or abs(lp.x_l[1]) > fall:
            return "fall"
        if self._goal is not None:
            gx, gy, r2 = self._goal
            dx: float = lp.pos_x - gx
            dy: float = lp.pos_y - gy
            if dx * dx + dy * dy <= r2:
                return "goal"
        elif any(self.world.indicator_red) and lp.speed < course.scoring.stop_speed_mps:
            return "stopped"
        if self.t >= self._time_limit:
            return "timeout"
        if self._stop_requested:
            return "request"
        return None

    def _frame(self, vx: float, vy: float, speed: float, events) -> Frame:
        lp, w = self.loop, self.world
        sens = lp.sensors
        return Frame(
            self.step_index,
            self.t,
            lp.pos_x,
            lp.pos_y,
            lp.psi,
            vx,
            vy,
            speed,
            lp.r * math.hypot(lp.plane_f.phi_dot_c, lp.plane_l.phi_dot_c),
            lp.psi_dot,
            lp.x_f,
            lp.x_l,
            lp.torso.delta,
            self.target,
            (lp.torso.tau_R_f, lp.torso.tau_R_l),
            (sens.tau_p_f, sens.tau_p_l),
            (lp.tau_f, lp.tau_l, lp.tau_z),
            lp.motors,
            (lp.f_ext_f, lp.f_ext_l),
            w.in_contact_now,
            self.clearance,
            w.indicator_red,
            w.projected_positions,
            tuple(events) if events else (),
        )  # positional, in field order: keywords cost more on this per-frame path

    def run(self, max_time: float | None = None) -> RunResult:
        """Run to the end (or for ``max_time`` [s] of simulated time, then reason ``request``)."""
        self.notify("on_start", self)
        limit = None if max_time is None else round(max_time * self.config.control_hz)
        while self.result is None:
            if limit is not None and self.step_index >= limit - 1:
                self.request_stop()
            self.step()
        self.notify("on_end", self, self.result)
        return self.result
