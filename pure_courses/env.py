"""A Gymnasium environment: learn a rider for a course (``gymnasium.make("pure_courses/Course-v0")``).

The environment drives the project's own loop (:class:`~pure_courses.loop.sim.Simulation`: torso
layer, sensors, hands-free controller, motors, dynamics, pymunk world, score keeper) with a rider
policy whose decision is the agent's action; nothing of the physics is copied here.

Action
    ``Box(-1, 1, (3,))``: desired sagittal lean (+ forward), frontal lean (+ left) and twist
    (+ counter-clockwise) as shares of the rider profile's range of motion (forward and backward
    leans scale separately). The torso layer then applies the rider's reaction delay, lean rate,
    hip torque limit and soft end stops, as for every other rider. Values beyond ±1 are clipped;
    a wrong shape or a non-finite value raises :class:`~pure_courses.api.ArgumentError`.
    One step is one rider decision: ``control_hz / rider_hz`` loop periods (10 ms).

Observation (``float32``; of what the rider's :class:`~pure_courses.loop.perception.Perception` holds at
the next decision, what a person could sense; body frame: x forward, y left; SI units; clipped to
generous bounds no ride reaches)
    ====================  ======================================================================
    ``0:2``               own velocity (forward, left) [m/s]
    ``2``                 yaw rate [rad/s]
    ``3:5``               heading as (cos, sin)
    ``5:8``               own torso lean (sagittal, frontal) and twist [rad]
    ``8:10``              seat tilt (sagittal, frontal) [rad]
    next ``2 K``          the route ahead: K points ``route_spacing_m`` apart along the rider's
                          smoothed route, from the nearest point on it (x, y each) [m]
    next ``R``            distance from the device centre to the first wall or floor tape
                          along R rays evenly around the body, the first straight ahead, at most
                          ``ray_range_m`` [m]
    next ``6 M``          the M nearest projected obstacles: present (1/0), position (x, y),
                          velocity relative to the device (x, y) [m, m/s], size (radius or half
                          the longer side) [m]; zeros when absent
    last                  the light: 1 when an indicator has turned red, else 0
    ====================  ======================================================================

Reward (in score points; weights are constructor arguments)
    ``progress_weight * 100 * Δ route completion`` (the score keeper's progress along the route,
    1 at the goal: over an episode it sums to ``progress_weight`` times the card's
    ``100 * route_completion``) minus, for each infraction the score keeper records in the step,
    its weight: by default ``penalty_weight * 100 * p`` with ``p`` the course's penalty of that
    kind (tape crossing, wall contact, projected-obstacle hit; missed gates when the episode
    ends, truncated or not, as the card counts them) and ``fall_penalty`` for a fall; minus
    ``time_penalty`` per simulated second. A timeout costs nothing beyond its missed gates.

Ends
    ``terminated`` at the goal (or at rest after the light turned red on the braking test) and on
    a fall; ``truncated`` at the course's time limit (or ``time_limit_s``). ``info`` holds
    ``score_card`` (the running :class:`~pure_courses.api.ScoreCard`; the final card at the end),
    ``score``, ``reason`` (``running`` until the end), ``t`` [s] and ``infractions`` (this step's).

Examples
--------
>>> import gymnasium, numpy as np
>>> import pure_courses
>>> env = gymnasium.make("pure_courses/Course-v0", course="hallway-forward")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, info["reason"]
((43,), 'running')
>>> obs, reward, terminated, truncated, info = env.step(np.array([0.5, 0.0, 0.0]))
>>> bool(terminated), bool(truncated), round(info["t"], 3)
(False, False, 0.01)
>>> env.close()
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ModuleNotFoundError as err:  # an optional dependency
    if err.name != "gymnasium":
        raise
    raise ModuleNotFoundError(
        "pure_courses.env needs gymnasium: pip install 'pure-courses[gym]'", name="gymnasium"
    ) from None

from pure_courses import scoring
from pure_courses._gym_registration import register
from pure_courses.api import (
    ArgumentError,
    ScoreCard,
    _generator,
    load_course,
    load_profile,
    sensitivity_overrides,
)
from pure_courses.body.profile import RiderProfile
from pure_courses.course import Course
from pure_courses.loop.perception import Perception, Policy
from pure_courses.loop.sim import SimConfig, Simulation
from pure_courses.policies.route import SAMPLE_SPACING_M, RiderRoute

__all__ = ["CourseEnv"]

RENDER_SIZE_PX = (1280, 720)  # the renderer's layout size (view.render.SIZE_PX)
_BASE_OBS = 10  # velocity 2, yaw rate 1, heading 2, lean and twist 3, tilt 2
MAX_SPEED_MPS = 10.0  # observation bounds: 5x the ball's top speed
MAX_RATE_RAD_S = 50.0
MAX_DISTANCE_M = 1000.0  # courses are rooms and buildings
ROUTE_CACHE = 16  # smoothed routes kept for courses switched between at reset


class _AgentRider(Policy):
    """The agent's last action as the rider's decision (held until the next one)."""

    name = "gymnasium"

    def __init__(self) -> None:
        self.target = (0.0, 0.0, 0.0)

    def reset(self, perception: Perception, profile, rng) -> None:
        self.target = (0.0, 0.0, 0.0)

    def decide(self, p: Perception) -> tuple[float, float, float]:
        return self.target


class CourseEnv(gymnasium.Env):
    """A rider on PURE on a course, one rider decision per step (see the module docstring).

    Parameters
    ----------
    course : str, path, Course or mapping
        Shipped name, course file, ``Course`` or course mapping (default ``hallway-forward``).
        ``reset(options={"course": ...})`` switches it, ``options={"family": NAME, "seed": N}``
        rides a generated course (the course generator's ``generate_course``).
    rider : str, path or RiderProfile
        Rider profile (default ``nominal``): its ranges of motion scale the action.
    scheme : str
        Hands-free scheme (default ``hacs3``); ``**sensitivities`` (``nu``, ``nu_p``, ``nu_i``,
        ``nu_z``) override the profile's.
    render_mode : {None, "human", "rgb_array"}
        ``human``: the pygame-ce window, painted every step; ``rgb_array``: ``render()`` returns
        the renderer's frame as an (H, W, 3) ``uint8`` array.
    progress_weight, penalty_weight, fall_penalty, time_penalty : float
        Reward weights (module docstring); ``penalty_weights`` maps an infraction kind
        (``tape_crossing``, ``wall_contact``, ``projected_hit``, ``missed_checkpoint``, ``fall``)
        to its weight, overriding the defaults.
    route_points, route_spacing_m, n_rays, ray_range_m, n_obstacles
        Shape of the observation: K route points, R rays, M obstacles.
    time_limit_s : float, optional
        Episode time limit [s] instead of the course's.
    render_size : (int, int)
        Frame size [px].
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(
        self,
        course: str | os.PathLike | Course | Mapping[str, Any] = "hallway-forward",
        rider: str | os.PathLike | RiderProfile = "nominal",
        scheme: str = "hacs3",
        *,
        render_mode: str | None = None,
        progress_weight: float = 1.0,
        penalty_weight: float = 1.0,
        fall_penalty: float = 100.0,
        time_penalty: float = 0.0,
        penalty_weights: Mapping[str, float] | None = None,
        route_points: int = 6,
        route_spacing_m: float = 0.5,
        n_rays: int = 8,
        ray_range_m: float = 4.0,
        n_obstacles: int = 2,
        time_limit_s: float | None = None,
        render_size: tuple[int, int] = RENDER_SIZE_PX,
        **sensitivities: float,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ArgumentError(
                "render_mode", f"expected None, 'human' or 'rgb_array', got {render_mode!r}"
            )
        for name, value, low in (
            ("route_points", route_points, 1),
            ("n_rays", n_rays, 1),
            ("n_obstacles", n_obstacles, 0),
        ):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ArgumentError(name, f"expected a whole number >= {low}, got {value!r}")
        for name, value in (("route_spacing_m", route_spacing_m), ("ray_range_m", ray_range_m)):
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ArgumentError(name, f"expected a positive number, got {value!r}")
        if time_limit_s is not None and not (
            isinstance(time_limit_s, int | float)
            and math.isfinite(time_limit_s)
            and time_limit_s > 0
        ):
            raise ArgumentError("time_limit_s", f"expected a positive number, got {time_limit_s!r}")
        self.render_mode = render_mode
        self.scheme = scheme
        self.sensitivities = sensitivity_overrides(scheme, sensitivities)
        self.profile = load_profile(rider)
        self.time_limit_s = time_limit_s
        self.progress_weight = float(progress_weight)
        self.penalty_weight = float(penalty_weight)
        self.fall_penalty = float(fall_penalty)
        self.time_penalty = float(time_penalty)
        unknown = set(penalty_weights or {}) - {*scoring.PENALISED, "fall"}
        if unknown:
            raise ArgumentError(
                "penalty_weights",
                f"unknown infraction kind {sorted(unknown)[0]!r}; valid: "
                f"{', '.join((*scoring.PENALISED, 'fall'))}",
            )
        self._weight_overrides = dict(penalty_weights or {})
        self.route_points = route_points
        self.route_spacing_m = float(route_spacing_m)
        self.n_rays = n_rays
        self.ray_range_m = float(ray_range_m)
        self.n_obstacles = n_obstacles
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.config = SimConfig()
        self._decision_steps = self.config.rider_every
        self._routes: dict[Course, RiderRoute] = {}  # the courses ridden last (equal by value)
        self._set_course(load_course(course))

        t = self.profile.torso
        self._action_scale = (t.lean_forward_rad, t.lean_backward_rad, t.lean_side_rad, t.twist_rad)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = self._observation_space()
        self._ray_dirs = [
            (math.cos(2 * math.pi * k / n_rays), math.sin(2 * math.pi * k / n_rays))
            for k in range(n_rays)
        ]
        self.sim: Simulation | None = None
        self.keeper: scoring.ScoreKeeper | None = None
        self._renderer = None
        self._window = None
        self._clock = None

    def _observation_space(self) -> spaces.Box:
        """Bounds a run stays within (values beyond them are clipped, which no run reaches
        before it falls): speeds, rates and angles generous, distances the arena's size."""
        k, m = self.route_points, self.n_obstacles
        n = _BASE_OBS + 2 * k + self.n_rays + 6 * m + 1
        high = np.empty(n, np.float64)
        high[0:2] = MAX_SPEED_MPS
        high[2] = MAX_RATE_RAD_S
        high[3:5] = 1.0
        high[5:10] = math.pi
        high[_BASE_OBS : _BASE_OBS + 2 * k] = MAX_DISTANCE_M
        rays = slice(_BASE_OBS + 2 * k, _BASE_OBS + 2 * k + self.n_rays)
        high[rays] = self.ray_range_m
        start = rays.stop
        high[start : start + 6 * m] = np.tile([1.0, *[MAX_DISTANCE_M] * 2, *[MAX_SPEED_MPS] * 2,
                                              MAX_DISTANCE_M], m)  # fmt: skip
        high[-1] = 1.0
        low = -high
        low[rays] = 0.0
        low[start : start + 6 * m : 6] = 0.0  # present
        low[start + 5 : start + 6 * m : 6] = 0.0  # size
        low[-1] = 0.0
        self._obs_low, self._obs_high = low.astype(np.float32), high.astype(np.float32)
        return spaces.Box(self._obs_low, self._obs_high, (n,), np.float32)

    # ------------------------------------------------------------------ course
    def _set_course(self, course: Course) -> None:
        self._given_course = course
        if self.time_limit_s is not None:
            course = dataclasses.replace(course, time_limit_s=float(self.time_limit_s))
        self.course = course
        route = self._routes.pop(course, None) or RiderRoute(course)
        self._routes[course] = route  # the most recent last
        while len(self._routes) > ROUTE_CACHE:
            del self._routes[next(iter(self._routes))]
        self.route = route
        self._rx, self._ry = route.x.tolist(), route.y.tolist()
        self._route_every = max(1, round(self.route_spacing_m / SAMPLE_SPACING_M))
        self._route_len = course.route_length_m or 1.0
        pens = course.scoring.penalties
        weights = {k: 100.0 * self.penalty_weight * getattr(pens, k) for k in scoring.PENALISED}
        weights["fall"] = self.fall_penalty
        weights.update(self._weight_overrides)
        self._weights = weights
        self._sizes = [
            ob.radius if ob.shape == "circle" else 0.5 * max(ob.size)
            for ob in course.projected_obstacles
        ]

    def _course_from_options(self, options: Mapping[str, Any]) -> Course | None:
        if not isinstance(options, Mapping):
            raise ArgumentError("options", f"expected a mapping, got {type(options).__name__}")
        unknown = set(options) - {"course", "family", "seed", "params"}
        if unknown:
            raise ArgumentError(
                "options",
                f"unknown key {sorted(unknown)[0]!r}; valid: course, family, seed, params",
            )
        if "family" in options:
            if "course" in options:
                raise ArgumentError("options", "give either 'course' or 'family', not both")
            gen = _generator()
            family = options["family"]
            names = list(gen.families())
            if family not in names:
                raise ArgumentError(
                    "options.family", f"unknown course family {family!r}; valid: {', '.join(names)}"
                )
            seed = options.get("seed", 0)
            if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
                raise ArgumentError("options.seed", f"expected a whole number, got {seed!r}")
            params = dict(options.get("params") or {})
            return load_course(gen.generate_course(family, int(seed), **params))
        if "course" in options:
            return load_course(options["course"])
        return None

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start a run: the course's start pose, upright, at rest (see the class docstring for
        ``options``). Returns ``(observation, info)``."""
        super().reset(seed=seed)
        if options:
            course = self._course_from_options(options)
            if course is not None and course != self._given_course:
                self._set_course(course)
        sim_seed = int(self.np_random.integers(0, 2**31 - 1))  # sensor noise (when configured)
        self._rider = _AgentRider()
        sim = Simulation(
            self.course,
            self.profile,
            self._rider,
            self.scheme,
            self.sensitivities,
            seed=sim_seed,
            config=self.config,
        )
        self.keeper = scoring.ScoreKeeper.for_simulation(sim, {"policy": _AgentRider.name})
        sim.add_observer(self.keeper)
        if self.render_mode is not None:
            self._attach_renderer(sim)
        self.sim = sim
        sim.notify("on_start", sim)
        self._cast = _ray_caster(sim.world.space)
        self._decision_dt = self._decision_steps * self.config.dt
        self._prev_t = sim.t - self._decision_dt
        self._prev_projected = tuple(  # where they were one decision before the start
            ob.position(self._prev_t) for ob in self.course.projected_obstacles
        )
        self._hint = _nearest_index(self._rx, self._ry, *self.course.start.position)
        self._completion = 0.0
        self._n_infractions = 0
        self._done = False
        self._card: ScoreCard | None = None
        obs = self._observation()
        if self.render_mode == "human":
            self.render()
        return obs, self._info(())

    def step(self, action):
        """One rider decision: hold ``action`` for ``control_hz / rider_hz`` loop periods."""
        if self.sim is None:
            raise RuntimeError("CourseEnv.step() before reset(): call reset() first")
        if self._done:
            raise RuntimeError("CourseEnv.step() after the episode ended: call reset() first")
        self._rider.target = self._target(action)
        sim = self.sim
        for _ in range(self._decision_steps):
            sim.step()
            if sim.result is not None:
                break
        keeper = self.keeper
        result = sim.result
        new = keeper.infractions[self._n_infractions :]  # what the keeper recorded this step
        self._n_infractions = len(keeper.infractions)
        if result is None:
            completion = min(1.0, keeper.progress / self._route_len)
        else:
            sim.notify("on_end", sim, result)
            self._card = card = ScoreCard.of(keeper.card)
            self._done = True
            completion = card.terms.get("route_completion", self._completion)
            new += [inf for inf in card.infractions if inf.kind == "missed_checkpoint"]
        reward = self.progress_weight * 100.0 * (completion - self._completion)
        self._completion = max(self._completion, completion)
        weights = self._weights
        for inf in new:
            reward -= weights.get(inf.kind, 0.0)
        reward -= self.time_penalty * self._decision_steps * self.config.dt
        terminated = result is not None and result.reason != "timeout"
        truncated = result is not None and result.reason == "timeout"
        obs = self._observation()
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), terminated, truncated, self._info(new)

    def _target(self, action) -> tuple[float, float, float]:
        if type(action) is np.ndarray and action.shape == (3,) and action.dtype.kind == "f":
            values = action.tolist()  # the common case, without a conversion
        else:
            try:
                a = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError):
                raise ArgumentError(
                    "action", f"expected 3 numbers (sagittal, frontal, twist), got {action!r}"
                ) from None
            if a.shape != (3,):
                raise ArgumentError(
                    "action", f"expected shape (3,) (sagittal, frontal, twist), got shape {a.shape}"
                )
            values = a.tolist()
        sag, front, turn = values
        if not (_finite(sag) and _finite(front) and _finite(turn)):
            raise ArgumentError("action", f"every value must be finite, got {values}")
        sag = 1.0 if sag > 1.0 else (-1.0 if sag < -1.0 else sag)
        front = 1.0 if front > 1.0 else (-1.0 if front < -1.0 else front)
        turn = 1.0 if turn > 1.0 else (-1.0 if turn < -1.0 else turn)
        fwd, back, side, twist = self._action_scale
        return (sag * (fwd if sag >= 0.0 else back), front * side, turn * twist)

    # ------------------------------------------------------------------ observation
    def _observation(self) -> np.ndarray:
        sim = self.sim
        lp = sim.loop
        x, y = sim.world.pos
        psi = lp.psi
        c, s = math.cos(psi), math.sin(psi)
        r = lp.r
        vf, vl = r * lp.x_f[3], r * lp.x_l[3]
        out = [vf, vl, lp.psi_dot, c, s, lp.x_f[2], lp.x_l[2], lp.torso.delta, lp.x_f[1], lp.x_l[1]]
        # The route ahead, from the nearest sample (searched from the last one).
        self._hint = i = self.route.project(x, y, self._hint).i
        rx, ry = self._rx, self._ry
        last = len(rx) - 1
        every = self._route_every
        for k in range(1, self.route_points + 1):
            j = i + k * every
            if j > last:
                j = last
            dx, dy = rx[j] - x, ry[j] - y
            out.append(c * dx + s * dy)
            out.append(-s * dx + c * dy)
        # Rays to walls and tape.
        reach = self.ray_range_m
        cast = self._cast
        for ux, uy in self._ray_dirs:
            out.append(
                reach * cast((x, y), (x + reach * (c * ux - s * uy), y + reach * (s * ux + c * uy)))
            )
        # Projected obstacles, nearest first.
        if self.n_obstacles:
            vx, vy = c * vf - s * vl, s * vf + c * vl
            now = sim.world.projected_positions
            prev, self._prev_projected = self._prev_projected, now
            h = (sim.t - self._prev_t) or self._decision_dt  # one decision, or less at the end
            self._prev_t = sim.t
            seen = []
            for (ox, oy), (px, py), size in zip(now, prev, self._sizes, strict=True):
                dx, dy = ox - x, oy - y
                seen.append(
                    (dx * dx + dy * dy, dx, dy, (ox - px) / h - vx, (oy - py) / h - vy, size)
                )
            seen.sort()
            for k in range(self.n_obstacles):
                if k < len(seen):
                    _, dx, dy, dvx, dvy, size = seen[k]
                    out += (1.0, c * dx + s * dy, -s * dx + c * dy, c * dvx + s * dvy,
                            -s * dvx + c * dvy, size)  # fmt: skip
                else:
                    out += (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        out.append(1.0 if any(sim.world.indicator_red) else 0.0)
        obs = np.array(out, dtype=np.float32)
        np.minimum(obs, self._obs_high, out=obs)  # two ufuncs: np.clip's wrapper costs more
        return np.maximum(obs, self._obs_low, out=obs)

    def _info(self, new) -> dict[str, Any]:
        if self._card is not None:
            card = self._card
            reason = card.reason
        else:
            card = self.keeper.finish("request", False)  # a new card, no gates judged yet
            try:
                card.__class__ = ScoreCard  # the subclass adds only attribute access: no copy
            except TypeError:  # a card class with another layout (slots)
                card = ScoreCard.of(card)
            card.reason = reason = "running"
        return {
            "score_card": card,
            "score": card.score,
            "reason": reason,
            "t": self.sim.t,
            "infractions": [inf.kind for inf in new],
        }

    # ------------------------------------------------------------------ rendering
    def _attach_renderer(self, sim: Simulation) -> None:
        import pygame

        from pure_courses.view.render import Renderer

        if self.render_mode == "rgb_array":
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        if not pygame.font.get_init():
            pygame.font.init()
        renderer = self._renderer
        if renderer is None or renderer.course is not self.course:
            renderer = self._renderer = Renderer.for_simulation(sim, self.render_size)
        renderer.reset()
        sim.add_observer(renderer)

    def render(self):
        """``rgb_array``: the current frame as an (H, W, 3) ``uint8`` array; ``human``: paint
        the window (at most ``metadata["render_fps"]`` frames per second: real time)."""
        if self.render_mode is None:
            gymnasium.logger.warn("CourseEnv.render() without a render_mode: nothing to render")
            return None
        if self.sim is None:
            raise RuntimeError("CourseEnv.render() before reset(): call reset() first")
        import pygame

        from pure_courses.view.render import HudState

        hud = HudState.from_sim(self.sim)
        if self.render_mode == "rgb_array":
            surface = pygame.Surface(self.render_size)
            self._renderer.draw(surface, None, hud)
            return np.transpose(pygame.surfarray.array3d(surface), (1, 0, 2)).copy()
        if self._window is None:
            pygame.display.init()
            self._window = pygame.display.set_mode(self.render_size)
            pygame.display.set_caption(f"PURE · {self.course.name} · gymnasium")
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        self._renderer.draw(self._window, None, hud)
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            import pygame

            pygame.display.quit()
            self._window = None


def _finite(v: float) -> bool:
    return v - v == 0.0  # False for nan and ±inf


def _nearest_index(xs: list[float], ys: list[float], x: float, y: float) -> int:
    """Index of the route sample nearest ``(x, y)`` (a full search, at reset)."""
    return min(range(len(xs)), key=lambda i: (xs[i] - x) ** 2 + (ys[i] - y) ** 2)


def _ray_caster(space):
    """``cast(start, end)``: the fraction of the way from start to end [0, 1] at which the ray
    first meets a wall or floor tape (1 when it meets none)."""
    from pure_courses.world import EDGE_FILTER

    first = space.segment_query_first

    def cast(start, end):
        hit = first(start, end, 0.0, EDGE_FILTER)
        return 1.0 if hit is None else hit.alpha

    return cast


register()
