"""The course as a pymunk world (SPEC.md §8).

Metres in pymunk (``collision_slop`` 1 mm). The device is a dynamic circle of the footprint
radius, driven at the ballbot dynamics' velocity within pymunk's step, after pymunk has moved it
and before the contact solver acts (setting ``body.velocity`` before ``step()`` tunnels through
walls): with a force ``m (v_cmd - v) / dt`` that Chipmunk's own velocity update turns into
``v_cmd`` (no Python callback per step). Walls are static segments; floor tape,
projected obstacles, checkpoints, the goal and indicators are sensors (they are light and paint
on the floor: no force); projected obstacles are kinematic bodies moved along their paths.

The contact impulse a wall gives the device is returned as a force ``F = impulse / dt`` that the
sim loop feeds into the planar dynamics (``Q_ext``), so the ball stops at the wall with the
pymunk body instead of the two drifting apart. Enter/exit of every sensor is reported as an
:class:`Event` with the time and place.

Counting rules: one ``tape_enter`` per episode of the footprint overlapping one tape polyline
(a polyline's segments together; corners do not count twice), one ``wall_contact`` per episode of
touching any wall, one ``projected_hit`` per entry into a projected obstacle, one ``checkpoint``
per gate the first time it is touched, ``indicator_red`` once when the speed first exceeds the
indicator's threshold (the light latches red).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from pure_courses.course import Course

__all__ = ["EDGE_FILTER", "Event", "World"]

DEVICE, WALL, TAPE, PROJECTED, CHECKPOINT, GOAL, INDICATOR = range(1, 8)
COLLISION_SLOP_M = 0.001
_EDGE_CATEGORY = 0b10  # walls and tape, for clearance queries and the environment's rays
EDGE_FILTER = pymunk.ShapeFilter(mask=_EDGE_CATEGORY)
_EDGE_SHAPES = pymunk.ShapeFilter(categories=_EDGE_CATEGORY)
_OTHER_SHAPES = pymunk.ShapeFilter(categories=0b1)


@dataclass(frozen=True, slots=True)
class Event:
    """Something that happened at time ``t`` [s] with the device centre at ``(x, y)`` [m].

    ``kind``: ``tape_enter``, ``tape_exit``, ``wall_contact``, ``wall_release``,
    ``projected_hit``, ``projected_exit``, ``checkpoint``, ``goal_enter``, ``indicator_red``
    (the world's), and ``goal``, ``fall``, ``timeout``, ``stopped``, ``request`` (the loop's).
    ``index`` names which tape polyline, obstacle, gate or indicator; ``value`` carries a number
    (impact speed [m/s] for wall contacts, speed for the indicator).
    """

    t: float
    kind: str
    x: float
    y: float
    index: int = -1
    value: float = 0.0
    detail: str = ""


class World:
    """pymunk space built from a :class:`~pure_courses.course.Course`.

    Parameters
    ----------
    course : Course
    footprint_radius_m : float
        Radius of the device + rider on the floor.
    mass_kg : float
        Mass of the pymunk device body: the effective mass of the ball centre for a push at the
        shroud (:meth:`PlanarModel.wall_effective_mass`), so the impulse that stops the body is
        the one that stops the ball in the dynamics.
    dt : float
        World step [s] (the control period).
    """

    def __init__(self, course: Course, footprint_radius_m: float, mass_kg: float, dt: float):
        self.course = course
        self.dt = dt
        self.radius = footprint_radius_m
        space = pymunk.Space()
        space.collision_slop = COLLISION_SLOP_M
        space.gravity = (0.0, 0.0)
        self.space = space
        self._v_cmd = (0.0, 0.0)
        body = pymunk.Body(mass_kg, math.inf)
        self._mass = float(mass_kg)
        shape = pymunk.Circle(body, footprint_radius_m)
        shape.collision_type = DEVICE
        shape.filter = _OTHER_SHAPES
        shape.elasticity = 0.0
        shape.friction = 0.0
        space.add(body, shape)
        self.body, self.device_shape = body, shape
        self._info: dict[pymunk.Shape, tuple[int, int]] = {}
        self._add_static(course)
        self._add_projected(course)
        self._touching: dict[tuple[int, int], int] = {}
        for other in (TAPE, PROJECTED, CHECKPOINT, GOAL):
            space.on_collision(DEVICE, other, begin=self._begin, separate=self._separate)
        space.on_collision(
            DEVICE, WALL, begin=self._begin, post_solve=self._post_solve, separate=self._separate
        )
        self.reset()

    # ------------------------------------------------------------------ building
    def _segment(self, a, b, ctype: int, index: int, sensor: bool) -> None:
        seg = pymunk.Segment(self.space.static_body, a, b, 0.0)
        seg.collision_type = ctype
        seg.filter = _EDGE_SHAPES if ctype in (WALL, TAPE) else _OTHER_SHAPES
        seg.sensor = sensor
        seg.elasticity = 0.0
        seg.friction = 0.0
        self.space.add(seg)
        self._info[seg] = (ctype, index)

    def _add_static(self, course: Course) -> None:
        # Group segments by the polyline they come from, so a corner is one contact; indices
        # count walls and tape separately, in the order of Course.labelled_segments.
        self.group_labels: dict[tuple[int, int], str] = {}
        for edges, ctype in (("wall", WALL), ("tape", TAPE)):
            groups: dict[str, int] = {}
            for label, (a, b) in course.labelled_segments(edges):
                index = groups.setdefault(label, len(groups))
                self.group_labels[(ctype, index)] = label
                self._segment(a, b, ctype, index, sensor=ctype == TAPE)
        for i, (a, b) in enumerate(course.checkpoints):
            self._segment(a, b, CHECKPOINT, i, sensor=True)
        goal = pymunk.Circle(self.space.static_body, course.goal.radius, course.goal.center)
        goal.sensor = True
        goal.collision_type = GOAL
        goal.filter = _OTHER_SHAPES
        self.space.add(goal)
        self._info[goal] = (GOAL, 0)
        for i, ind in enumerate(course.indicators):
            disc = pymunk.Circle(self.space.static_body, ind.radius, ind.center)
            disc.sensor = True
            disc.collision_type = INDICATOR
            disc.filter = _OTHER_SHAPES
            self.space.add(disc)
            self._info[disc] = (INDICATOR, i)

    def _add_projected(self, course: Course) -> None:
        self.projected_bodies: list[pymunk.Body] = []
        for i, ob in enumerate(course.projected_obstacles):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            if ob.shape == "circle":
                shape = pymunk.Circle(body, ob.radius)
            else:
                w, h = ob.size
                shape = pymunk.Poly.create_box(body, (w, h))
            shape.sensor = True
            shape.collision_type = PROJECTED
            shape.filter = _OTHER_SHAPES
            self.space.add(body, shape)
            self._info[shape] = (PROJECTED, i)
            self.projected_bodies.append(body)
        self._projected = list(zip(self.projected_bodies, course.projected_obstacles, strict=True))
        self._next_positions = [(0.0, 0.0)] * len(self._projected)

    # ------------------------------------------------------------------ pymunk callbacks
    def _where(self) -> tuple[float, float]:
        p = self.body.position  # inside a step (callbacks) pymunk has already moved the body
        return p.x, p.y

    def _begin(self, arb: pymunk.Arbiter, space, data) -> None:
        ctype, index = self._info[arb.shapes[1]]
        key = (ctype, index if ctype != WALL else 0)
        n = self._touching.get(key, 0)
        self._touching[key] = n + 1
        if n:
            return
        x, y = self._where()
        t = self._t_next
        if ctype == WALL:
            nx, ny = arb.normal
            speed = abs(self._v_cmd[0] * nx + self._v_cmd[1] * ny)
            label = self.group_labels.get((WALL, index), "")
            self.events.append(Event(t, "wall_contact", x, y, index, speed, label))
        elif ctype == TAPE:
            self.events.append(
                Event(t, "tape_enter", x, y, index, 0.0, self.group_labels[(TAPE, index)])
            )
        elif ctype == PROJECTED:
            self.events.append(Event(t, "projected_hit", x, y, index))
        elif ctype == CHECKPOINT and index not in self.gates_passed:
            self.gates_passed.append(index)
            self.events.append(Event(t, "checkpoint", x, y, index))
        elif ctype == GOAL:
            self.events.append(Event(t, "goal_enter", x, y))

    def _separate(self, arb: pymunk.Arbiter, space, data) -> None:
        info = self._info.get(arb.shapes[1])
        if info is None:  # the space is being torn down
            return
        ctype, index = info
        key = (ctype, index if ctype != WALL else 0)
        n = self._touching.get(key, 0) - 1
        self._touching[key] = max(0, n)
        if n > 0 or self._resetting:
            return
        x, y = self._where()
        t = self._t_next
        if ctype == WALL:
            self.events.append(Event(t, "wall_release", x, y))
        elif ctype == TAPE:
            self.events.append(
                Event(t, "tape_exit", x, y, index, 0.0, self.group_labels[(TAPE, index)])
            )
        elif ctype == PROJECTED:
            self.events.append(Event(t, "projected_exit", x, y, index))

    def _post_solve(self, arb: pymunk.Arbiter, space, data) -> None:
        jx, jy = arb.total_impulse  # on the first shape's body: the device
        self._jx += jx
        self._jy += jy
        nx, ny = arb.normal  # from the device into the wall
        self._nx += nx
        self._ny += ny
        self._solved = True

    # ------------------------------------------------------------------ stepping
    def reset(self, t: float = 0.0) -> None:
        """Put the device at the course start, obstacles at time ``t`` and clear all state."""
        self._resetting = True
        start = self.course.start
        self.body.position = (start.x, start.y)
        self.pos = (start.x, start.y)
        self.body.velocity = (0.0, 0.0)
        self._v_cmd = (0.0, 0.0)
        self.space.reindex_shapes_for_body(self.body)
        self.t = t
        self._t0 = t
        self._steps = 0
        self._t_next = t
        self._jx = self._jy = self._nx = self._ny = 0.0
        self._solved = False
        self.force = (0.0, 0.0)
        self.wall_normal = (0.0, 0.0)
        self.in_contact_now = False
        self.events: list[Event] = []
        self.gates_passed: list[int] = []
        self.indicator_red: tuple[bool, ...] = (False,) * len(self.course.indicators)
        self.projected_positions = tuple(ob.position(t) for ob in self.course.projected_obstacles)
        for body, pos in zip(self.projected_bodies, self.projected_positions, strict=True):
            body.position = pos
            body.velocity = (0.0, 0.0)
        self.space.step(1e-9)  # settle the contact graph at the start pose
        self.events.clear()
        self._jx = self._jy = 0.0
        self._resetting = False

    @property
    def position(self) -> tuple[float, float]:
        """Where pymunk has the device centre [m] (read once per step: :attr:`pos`)."""
        return self.pos

    def _read_position(self) -> None:
        p = self.body.position
        self.pos = (p.x, p.y)

    def step(self, vx: float, vy: float) -> list[Event]:
        """Advance the world one ``dt`` with the device driven at ``(vx, vy)`` [m/s] (world frame).

        The indicators are updated by :meth:`update_indicators`, once the dynamics have
        advanced over the step. Returns the events of this step.
        Afterwards ``pos`` is where pymunk put the device, ``in_contact_now`` whether it touches a
        wall, ``force`` the mean wall force on it over the step [N, world frame] and
        ``wall_normal`` the unit normal from the device into the walls (zero when none).
        ``indicator_red`` and ``projected_positions`` are tuples, replaced (never mutated) when
        they change, so frames and perceptions can share them.
        """
        dt = self.dt
        self._steps += 1
        t1 = self._t0 + self._steps * dt  # exact multiples of dt, no running sum
        self._t_next = t1
        self.events = []
        nxt = self._next_positions
        for i, (body, ob) in enumerate(self._projected):
            p0 = self.projected_positions[i]
            p1 = nxt[i] = ob.position(t1)
            body.velocity = ((p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt)
        self._v_cmd = (vx, vy)
        self._jx = self._jy = self._nx = self._ny = 0.0
        self._solved = False
        # Chipmunk's step: positions move with the solved velocities of the last step, then
        # v += f dt / m (forces reset), then contacts are solved. The force makes that v_cmd.
        body = self.body
        v = body.velocity
        k = self._mass / dt
        body.force = ((vx - v.x) * k, (vy - v.y) * k)
        self.space.step(dt)
        self._read_position()
        if self._solved:  # post_solve ran: the device touches a wall this step
            self.force = (self._jx / dt, self._jy / dt)
            norm = math.hypot(self._nx, self._ny) or 1.0
            self.wall_normal = (self._nx / norm, self._ny / norm)
            self.in_contact_now = True
        else:
            self.force = (0.0, 0.0)
            self.wall_normal = (0.0, 0.0)
            self.in_contact_now = False
        self.t = t1
        # Keep projected obstacles exactly on their paths (no drift from integrating velocity).
        if nxt:
            for i, (body, _) in enumerate(self._projected):
                body.position = nxt[i]
            self.projected_positions = tuple(nxt)
        return self.events

    def update_indicators(self, speed: float) -> list[Event]:
        """Turn (and latch) an indicator red when ``speed`` [m/s] exceeds its threshold; the
        events are added to this step's :attr:`events`."""
        for i, ind in enumerate(self.course.indicators):
            if not self.indicator_red[i] and speed > ind.threshold_mps:
                red = list(self.indicator_red)
                red[i] = True
                self.indicator_red = tuple(red)  # a new tuple: frames may hold the old one
                x, y = self._where()
                self.events.append(Event(self.t, "indicator_red", x, y, i, speed))
        return self.events

    def clearance(self, max_distance: float = 2.0) -> float:
        """Distance [m] from the footprint's edge to the nearest wall or tape (``max_distance``
        if nothing is that close); negative when overlapping."""
        hit = self.space.point_query_nearest(
            self.body.position, max_distance + self.radius, EDGE_FILTER
        )
        if hit is None:
            return max_distance
        return hit.distance - self.radius
