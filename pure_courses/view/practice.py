"""Practice mode (SPEC.md §13): ride a course with the keyboard rider in a real-time pygame window.

One loop serves the window and the headless mode. Each pass of :meth:`PracticeSession.tick`
handles the queued pygame events (the session's keys, then the rider's), advances the simulation
by the wall time that passed, and paints one frame::

    render_hz   = 60    # [Hz] window frames (fps)
    control_hz  = 200   # [Hz] simulation steps (sim.config), ~3.3 per window frame
    rider_hz    = 100   # [Hz] the keyboard rider's decisions (sim.config)

Wall time accumulates and the simulation takes ``floor(acc · control_hz)`` steps, so simulated time
follows the clock; when a pass needs more than :data:`MAX_CATCH_UP_S` of steps the backlog is
dropped (the HUD says the simulation is slower than real time) instead of spiralling. Headless, the
same pass is fed a nominal ``1 / fps`` per pass and never waits or paints, so it runs as fast as
the simulation can (with SDL's dummy video driver; the keyboard rider then plays its key script).

In a window the ride opens with the help and a visible 3-2-1 (:data:`COUNTDOWN_S`); the clock
starts at the first riding key after it, and whenever the help overlay shows, time stands still.

Session keys: H help overlay, P pause, R restart (the attempt so far is kept), Esc ends the
attempt and shows the end card (Esc again, or Q, quits), Tab (Shift+Tab) chooses which of the
scheme's sensitivities +/- changes (by :data:`SENSITIVITY_STEP`, within [0, 1]), C (Shift+C)
switches to the next (previous) hands-free scheme from the next step (a key script's ``c`` too;
what carries over: :mod:`pure_courses.control.switch`); every other key goes to the rider. At the end of each attempt (goal, fall, time limit, ``quit``, ``max-time``) the
score card is shown on the screen and printed to the terminal, and its files are written: attempt
``n > 1`` goes to ``NAME-attemptN.json`` beside ``NAME.json`` (the card and the recording alike).
Ctrl-C in the terminal ends the attempt the same way, writes its files and re-raises (exit 130).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pygame

from pure_courses.errors import PureCoursesError
from pure_courses.scoring import ScoreCard, ScoreKeeper
from pure_courses.view.card import card_lines, card_title
from pure_courses.view.render import SIZE_PX, HudState, Renderer
from pure_courses.view.snapshot import SnapshotRequest, due

__all__ = [
    "COUNTDOWN_S",
    "MAX_CATCH_UP_S",
    "NO_DISPLAY",
    "RENDER_HZ",
    "SENSITIVITY_STEP",
    "PracticeSession",
    "attempt_path",
    "display_available",
]

RENDER_HZ = 60.0  # [Hz] window frames
MAX_CATCH_UP_S = 0.25  # [s] most simulated time one window frame may catch up
SENSITIVITY_STEP = 0.05  # one press of +/-
MESSAGE_S = 1.5  # [s] how long a message stays on the map
COUNTDOWN_S = 3.0  # [s] the 3-2-1 before a window ride can start
NO_DISPLAY = "no display: use --headless --key-script FILE"


def display_available() -> bool:
    """Whether a window can be shown: SDL's dummy/offscreen drivers show nothing, and on Linux
    without ``DISPLAY`` or ``WAYLAND_DISPLAY`` no window opens."""
    import sys

    if os.environ.get("SDL_VIDEODRIVER", "").lower() in ("dummy", "offscreen"):
        return False
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def attempt_path(path: str | Path, attempt: int) -> Path:
    """The file of attempt ``attempt``: ``card.json`` for the first, ``card-attempt2.json``
    (``ride-attempt2.json.gz``) for the second, and so on.

    >>> str(attempt_path("out/ride.json.gz", 3))
    'out/ride-attempt3.json.gz'
    """
    path = Path(path)
    if attempt <= 1:
        return path
    name = path.name
    suffix = "".join(path.suffixes[-2:]) if name.endswith(".gz") else path.suffix
    stem = name[: len(name) - len(suffix)] if suffix else name
    return path.with_name(f"{stem}-attempt{attempt}{suffix}")


_PLUS = {pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS}
_MINUS = {pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_UNDERSCORE}


class PracticeSession:
    """A practice ride: a simulation with a keyboard rider, a renderer, a score keeper and keys.

    Parameters
    ----------
    sim : Simulation
        Its policy receives the pygame key events (``policy.handle_event(event)``), as the keyboard
        rider does; any policy works (the key events are then ignored).
    headless : bool
        No waiting and no painting (SDL's dummy driver): as fast as the simulation runs.
    max_seconds : float, optional
        End the run (reason ``max-time``, status timeout) after this much simulated time [s].
    fps : float
        Window frames per second (also the headless pass length, ``1 / fps`` of simulated time).
    size : (int, int)
        Window size [px].
    snapshots : iterable of SnapshotRequest
        Moments to save as PNG: the window as painted (HUD, overlays); ``end`` requests show the
        end screen with the score card.
    json_out : path, optional
        Where to write the score card as JSON at the end.
    console : rich.console.Console, optional
        Where to print the score card (default: standard output).
    countdown_s : float, optional
        The count before a window ride can start [s] (default :data:`COUNTDOWN_S`; headless: no
        count and no wait for a key).
    recorder : Recorder, optional
        The input recorder observing ``sim``: each attempt's recording goes to its own file.

    Notes
    -----
    The renderer (:attr:`renderer`) and the score keeper (:attr:`keeper`) are registered as
    observers of ``sim``. Every observer of ``sim`` gets ``on_start`` when the ride opens and on
    each restart, and ``on_end`` when an attempt ends (goal, fall, time limit, quit), so a recorder
    or a Rerun sink sees each attempt as a run. The card's run information carries the
    scheme and sensitivities the attempt ended with and their live changes
    (``sensitivity_changes``: time, name, value; ``scheme_changes``: time, from, scheme). A recorder records the live changes too, so a replay reproduces the attempt.
    """

    def __init__(
        self,
        sim: Any,
        *,
        headless: bool = False,
        max_seconds: float | None = None,
        fps: float = RENDER_HZ,
        size: tuple[int, int] = SIZE_PX,
        snapshots: Iterable[SnapshotRequest] = (),
        json_out: str | Path | None = None,
        console: Any = None,
        countdown_s: float | None = None,
        recorder: Any = None,
    ):
        self.sim = sim
        self.headless = headless
        self.fps = float(fps)
        self.size = size
        self.max_steps = None if max_seconds is None else round(max_seconds * sim.config.control_hz)
        self.snapshots = list(snapshots)
        self.json_out = None if json_out is None else Path(json_out)
        self.console = console
        self.renderer = Renderer.for_simulation(sim, size)
        self.keeper = ScoreKeeper.for_simulation(sim, {"policy": getattr(sim.policy, "name", "")})
        sim.add_observer(self.renderer)
        sim.add_observer(self.keeper)
        self.sensitivity_names = list(sim.loop.sensitivities())
        self._scheme_values = dict(sim.loop.sensitivities())  # a scheme switched back finds them
        self.scheme_changes: list[dict[str, float | str]] = []  # live switches this attempt
        self.selected = 0
        self.paused = False
        self.show_help = not headless
        self.running = False
        self.card: ScoreCard | None = None
        self.cards: list[ScoreCard] = []  # one per finished attempt
        self.surface: pygame.Surface | None = None
        self._message, self._message_s = "", 0.0
        self._acc_s = 0.0
        self.lagging = False
        self.changes: list[dict[str, float | str]] = []  # live sensitivity changes this attempt
        self.recording = False  # a recorder listens (live changes are recorded with the inputs)
        self.attempt = 1
        self.countdown_s = 0.0 if headless else COUNTDOWN_S if countdown_s is None else countdown_s
        self._count_left = self.countdown_s
        self.waiting = not headless  # for the first riding key after the count
        self.recorder = None
        self._record_base: Path | None = None
        if recorder is not None:
            self.set_recorder(recorder)

    def set_recorder(self, recorder: Any) -> None:
        """Write each attempt's recording beside the first (:func:`attempt_path`)."""
        self.recorder = recorder
        self.recording = True
        self._record_base = None if recorder.path is None else Path(recorder.path)

    # ------------------------------------------------------------------ state
    @property
    def finished(self) -> bool:
        """Whether the current attempt has ended (the end screen is showing)."""
        return self.card is not None

    @property
    def selected_name(self) -> str | None:
        """The sensitivity that +/- changes."""
        names = self.sensitivity_names
        return names[self.selected % len(names)] if names else None

    def hud(self) -> HudState:
        """The HUD state now: scheme, sensitivities, selection, overlays."""
        state = HudState.from_sim(
            self.sim,
            selected=self.selected_name,
            paused=self.paused,
            show_help=self.show_help,
            message=self._message if self._message_s > 0.0 else "",
            lagging=self.lagging,
            interactive=True,
            countdown=self._countdown_text(),
        )
        pressed = getattr(self.sim.policy, "pressed_names", None)
        if pressed is not None:
            state.held = tuple(pressed())
        if self.card is not None:
            state.card_title = card_title(self.card)
            state.card_lines = tuple(card_lines(self.card))
        return state

    def _countdown_text(self) -> str:
        if not self.waiting or self.finished:
            return ""
        if self._count_left > 0.0:
            return str(math.ceil(self._count_left - 1e-9))
        return "GO — press a riding key (W A S D, arrows)"

    def say(self, text: str) -> None:
        """Show ``text`` on the map for :data:`MESSAGE_S` seconds."""
        self._message, self._message_s = text, MESSAGE_S

    # ------------------------------------------------------------------ lifecycle
    def open(self) -> None:
        """Initialise pygame's display (the dummy driver when headless) and start the run."""
        if self.headless:
            os.environ["SDL_VIDEODRIVER"] = "dummy"
        try:
            pygame.display.init()
            pygame.font.init()
            if self.headless:
                self.surface = pygame.Surface(self.size)
            else:
                self.surface = pygame.display.set_mode(self.size)
                pygame.display.set_caption(f"PURE practice · {self.sim.course.name}")
        except pygame.error as err:
            raise PureCoursesError(
                f"cannot open the practice window ({err}); on a machine without a display use "
                "--headless --key-script FILE"
            ) from None
        pygame.key.set_repeat(0)
        self.running = True
        self.sim.notify("on_start", self.sim)

    def close(self) -> None:
        """Close the window (pygame's display is shut down)."""
        self.running = False
        if not self.headless:
            pygame.display.quit()

    def restart(self) -> None:
        """Back to the start: time, pose, torso, infractions, trail, score (the sensitivities as
        adjusted are kept, so a rider can retry a setting). An attempt still running is ended
        first (reason ``quit``) and its files written; the next attempt writes its own."""
        self.end_attempt()
        self.sim.reset()
        self.card = None
        self.changes = []
        self.scheme_changes = []
        self.paused = False
        self._acc_s = 0.0
        self.attempt += 1
        self._count_left = self.countdown_s
        self.waiting = not self.headless
        if self.recorder is not None and self._record_base is not None:
            self.recorder.path = attempt_path(self._record_base, self.attempt)
        self.sim.notify("on_start", self.sim)
        self.say(f"attempt {self.attempt}")

    def end_attempt(self, reason: str = "quit") -> None:
        """End the attempt now (reason ``quit`` or ``max-time``), score it and write its files;
        nothing happens when it has already ended."""
        if self.finished:
            return
        self.keeper.end_reason = reason
        self.sim.request_stop()
        self._step(1, check_limit=False)

    def quit(self) -> None:
        """End the ride; an attempt still running is ended (reason ``quit``) and scored."""
        self.end_attempt()
        self.running = False

    # ------------------------------------------------------------------ keys
    def handle_event(self, event: pygame.event.Event) -> None:
        """Session keys first (Esc, H, P, R, Tab, +/-); everything else goes to the rider."""
        if event.type == pygame.QUIT:
            self.quit()
            return
        if self.finished and event.type == pygame.KEYDOWN and event.key == pygame.K_q:
            self.quit()  # on the end card Q quits (while riding it twists)
            return
        if event.type == pygame.WINDOWFOCUSLOST:  # keys released elsewhere would stay held
            release = getattr(self.sim.policy, "release_all", None)
            if release is not None:
                release()
            return
        if event.type == pygame.KEYDOWN and self._session_key(event):
            return
        handler = getattr(self.sim.policy, "handle_event", None)
        if handler is not None and handler(event) and event.type == pygame.KEYDOWN:
            if self.waiting and not self.show_help and self._count_left <= 0.0:
                self.waiting = False  # the clock starts at the first riding key after 3-2-1
            self.show_help = False  # the first riding key closes the help

    def _session_key(self, event: pygame.event.Event) -> bool:
        key = event.key
        if key == pygame.K_ESCAPE:
            if self.finished:
                self.quit()
            else:
                self.end_attempt()  # the end card; Esc again (or Q) quits
        elif key == pygame.K_h:
            self.show_help = not self.show_help
        elif key == pygame.K_p:
            self.paused = not self.paused
        elif key == pygame.K_r:
            self.restart()
        elif key == pygame.K_TAB and self.sensitivity_names:
            back = bool(getattr(event, "mod", 0) & pygame.KMOD_SHIFT)
            self.selected = (self.selected + (-1 if back else 1)) % len(self.sensitivity_names)
            self.say(f"+/− now changes {self.selected_name}")
        elif key == pygame.K_c:
            self.switch_scheme(-1 if getattr(event, "mod", 0) & pygame.KMOD_SHIFT else +1)
        elif key in _PLUS:
            self.adjust(+1)
        elif key in _MINUS:
            self.adjust(-1)
        else:
            return False
        return True

    def adjust(self, direction: int) -> float | None:
        """Raise (``+1``) or lower (``-1``) the selected sensitivity by one step, within [0, 1];
        the scheme uses it from the next step. Returns the new value."""
        name = self.selected_name
        if name is None:
            return None
        value = self.sim.loop.sensitivities()[name] + direction * SENSITIVITY_STEP
        value = min(1.0, max(0.0, round(value, 6)))
        self.sim.loop.set_sensitivities(**{name: value})
        self.changes.append({"t": self.sim.t, "name": name, "value": value})
        self.say(f"{name} = {value:.2f}")
        return value

    def switch_scheme(self, direction: int = +1) -> str:
        """Switch to the next (``+1``) or previous (``-1``) registered scheme from the next step;
        its sensitivities are those it shares with the current one, else the values it had
        earlier in the session, else the rider's. Returns the new scheme's name."""
        from pure_courses.control.schemes import scheme_names
        from pure_courses.control.switch import switch_scheme

        loop = self.sim.loop
        names = scheme_names()
        was = loop.scheme_name
        here = names.index(was) if was in names else -1
        name = names[(here + direction) % len(names)]
        self._scheme_values.update(loop.sensitivities())
        switch_scheme(loop, name, self._scheme_values)
        self.sensitivity_names = list(loop.sensitivities())
        self.selected = 0
        t = self.sim.step_index * self.sim.config.dt
        if self.scheme_changes and self.scheme_changes[-1]["t"] == t:
            was = self.scheme_changes.pop()["from"]  # two presses between the same steps: one
        self.scheme_changes.append({"t": t, "from": was, "scheme": name})
        self.say(f"scheme {name.upper()}")
        return name

    def _scripted_session_keys(self) -> None:
        pending = getattr(self.sim.policy, "session_keys", None)
        while pending:
            if pending.pop(0) == "c":
                self.switch_scheme(+1)

    # ------------------------------------------------------------------ the loop
    def tick(self, wall_dt: float | None = None) -> None:
        """One pass: handle queued events, advance by ``wall_dt`` [s] (default ``1 / fps``) of
        simulated time unless paused or ended, save due snapshots, paint (not headless)."""
        wall_dt = 1.0 / self.fps if wall_dt is None else wall_dt
        for event in pygame.event.get():
            self.handle_event(event)
            if not self.running:
                return
        self._message_s = max(0.0, self._message_s - wall_dt)
        if self.waiting:
            if not (self.show_help or self.paused or self.finished):
                self._count_left = max(0.0, self._count_left - wall_dt)
        elif not (self.paused or self.finished or self.show_help):
            hz = self.sim.config.control_hz
            self._acc_s += wall_dt
            self.lagging = self._acc_s > MAX_CATCH_UP_S
            self._acc_s = min(self._acc_s, MAX_CATCH_UP_S)
            n = math.floor(self._acc_s * hz + 1e-9)
            self._acc_s -= n / hz
            self._step(n)
        self._snapshots()
        if not self.headless:
            self.draw()
            pygame.display.flip()

    def _step(self, n: int, check_limit: bool = True) -> None:
        sim = self.sim
        for _ in range(n):
            if check_limit and self.max_steps is not None and sim.step_index >= self.max_steps - 1:
                self.keeper.end_reason = "max-time"
                if self.recorder is not None:
                    self.recorder.end_reason = "max-time"
                sim.request_stop()
            sim.step()
            if sim.result is not None:
                self._end()
                return
            self._scripted_session_keys()

    def _end(self) -> None:
        sim = self.sim
        self.keeper.run_info["sensitivities"] = dict(sim.loop.sensitivities())
        self.keeper.run_info["sensitivity_changes"] = list(self.changes)
        self.keeper.run_info["scheme"] = sim.loop.scheme_name
        if self.scheme_changes:
            self.keeper.run_info["scheme_changes"] = list(self.scheme_changes)
        else:  # an earlier attempt's switches are not this one's
            self.keeper.run_info.pop("scheme_changes", None)
        self.keeper.run_info["attempt"] = self.attempt
        sim.notify("on_end", sim, sim.result)
        self.keeper.end_reason = None
        self.card = self.keeper.card
        self.cards.append(self.card)
        self._print_card()
        if self.json_out is not None and str(self.json_out) == "-":
            import sys

            sys.stdout.write(json.dumps(self.card.to_dict(), indent=2) + "\n")
        elif self.json_out is not None:
            path = attempt_path(self.json_out, self.attempt)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self.card.to_dict(), indent=2) + "\n")

    def _print_card(self) -> None:
        from pure_courses.report import print_card

        console = self.console
        if console is None and self.json_out is not None and str(self.json_out) == "-":
            from rich.console import Console

            console = Console(stderr=True)  # stdout carries the JSON
        print_card(self.card, console)

    def draw(self, surface: pygame.Surface | None = None) -> pygame.Surface:
        """Paint the current frame, HUD and overlays onto ``surface`` (default: the window)."""
        surface = surface or self.surface
        if surface is None:
            surface = self.surface = pygame.Surface(self.size)
        frame = None
        if self.renderer.last_frame is None:  # before the clock starts: PURE at the start
            frame = self.sim._frame(0.0, 0.0, 0.0, ())
        self.renderer.draw(surface, frame, self.hud())
        return surface

    def _snapshots(self) -> None:
        if not self.snapshots:
            return
        ready = due(self.snapshots, self.sim.t)
        if self.finished:
            ready += [r for r in self.snapshots if r.at_end]
            self.snapshots = [r for r in self.snapshots if not r.at_end]
        for request in ready:
            self._snapshot(request)

    def _snapshot(self, request: SnapshotRequest) -> None:
        """A moment as the window shows it; the end as the whole trajectory with the card
        beside the map."""
        if self.card is None:
            self.renderer.snapshot(request.path, None, self.hud())
            return
        from pure_courses.view.snapshot import END_LISTED

        lines = card_lines(self.card, listed=END_LISTED)
        shown = self.card.infractions[:END_LISTED]
        self.renderer.end_snapshot(request.path, card_title(self.card), lines, shown)

    def run(self) -> ScoreCard | None:
        """Ride until quit (window) or until the run ends (headless); returns the last card."""
        if not self.running:
            self.open()
        clock = None if self.headless else pygame.time.Clock()
        try:
            while self.running:
                wall_dt = None if clock is None else clock.tick(self.fps) / 1000.0
                self.tick(wall_dt)
                if self.headless and self.finished:
                    self.running = False
            if self.card is not None:  # times the run never reached: the end screen
                for request in self.snapshots:
                    self._snapshot(request)
                self.snapshots.clear()
        except KeyboardInterrupt:  # Ctrl+C: end, score and write the attempt, then exit 130
            self.end_attempt()
            self.running = False
            raise
        finally:
            self.close()
        return self.card
