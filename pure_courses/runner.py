"""One scored run from names and files: what ``pure-courses run`` and every batch worker call."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pure_courses.body import RiderProfile, load_profile
from pure_courses.course import Course, load_course
from pure_courses.errors import ConfigError, PureCoursesError
from pure_courses.loop.sim import SimConfig, Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy
from pure_courses.scoring import ScoreCard, ScoreKeeper

__all__ = ["RunSpec", "build_simulation", "resolve_course", "run_once"]

SENSITIVITY_KEYS = ("nu", "nu_p", "nu_i", "nu_z")
_NO_REQUIRED_OPTIONS = ("scripted", "keyboard")  # policies whose options all have defaults


def course_path(name_or_path: str | Path) -> Path:
    """The file of a course given as a path, or as the name of a shipped course (``braking``,
    ``turn-left-0.6``...); a :class:`PureCoursesError` listing the shipped ones otherwise."""
    path = Path(name_or_path)
    if path.exists():
        return path
    shipped = courses_dir() / f"{name_or_path}.yaml"
    if path.suffix not in (".yaml", ".yml") and "/" not in str(name_or_path) and shipped.exists():
        return shipped
    names = ", ".join(sorted(p.stem for p in courses_dir().glob("*.yaml")))
    raise PureCoursesError(
        f"{name_or_path}: no such course file or shipped course; shipped: {names}"
    )


def resolve_course(name_or_path: str | Path) -> Course:
    """Load a course given as a path or a shipped name (:func:`course_path`)."""
    return load_course(course_path(name_or_path))


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines a run; its :attr:`key` names it in results (and seeds it)."""

    course: str  # path or shipped name
    rider: str = "nominal"  # path or shipped profile name
    scheme: str = "hacs3"
    sensitivities: tuple[tuple[str, float], ...] = ()  # overrides of the profile's
    seed: int = 0
    policy: str = "scripted"
    policy_options: tuple[tuple[str, Any], ...] = field(default=())

    @property
    def key(self) -> str:
        sens = ",".join(f"{k}={_exact(v)}" for k, v in sorted(self.sensitivities))
        return f"{Path(self.course).stem}|{Path(self.rider).stem}|{self.scheme}|{sens}|seed={self.seed}"


def _exact(value: float) -> str:
    """``%g`` when that is exact (the usual keys: ``0.5``, ``1``), else the shortest round trip:
    two different values never share a key.

    >>> _exact(0.5), _exact(1.0), _exact(0.5000001)
    ('0.5', '1', '0.5000001')
    """
    short = f"{value:g}"
    return short if float(short) == value else repr(float(value))


def load_policy_spec(text: str) -> tuple[str, dict[str, Any]]:
    """``NAME`` or a YAML/JSON policy file ``{name: NAME, option: value...}`` -> (name, options).

    The options are checked against the policy's model (:mod:`pure_courses.config.policy`):
    an unknown option, a timeline without points or a NaN lean is one ConfigError line.
    Lists in the options become tuples (so a run spec stays hashable).
    """
    if text in _NO_REQUIRED_OPTIONS:
        return text, {}  # nothing to check: spares building the policy models in every run
    from pure_courses.config.policy import policy_options

    if not text.endswith((".yaml", ".yml", ".json")):
        try:
            name, options = policy_options({"name": text}, "--policy")
        except ConfigError as err:
            key = "" if err.key == "name" else err.key  # the option names the policy itself
            raise ConfigError(err.file, key, err.message) from None
    else:
        from pure_courses.config.kinds import read_document, require_content

        doc = read_document(text, "a policy file")
        require_content(doc, "a policy file is {name: NAME, option: value, ...}")
        name, options = policy_options(doc.data, doc.source, doc.lines)
    return name, {k: frozen(v) for k, v in options.items()}


def frozen(value: Any) -> Any:
    """Lists (nested) as tuples, so options can sit in a frozen, hashable run spec."""
    return tuple(frozen(x) for x in value) if isinstance(value, list) else value


def build_simulation(
    course: Course,
    profile: RiderProfile,
    scheme: str = "hacs3",
    sensitivities: dict[str, float | None] | None = None,
    seed: int = 0,
    policy: str = "scripted",
    policy_options: dict[str, Any] | None = None,
    config: SimConfig | None = None,
) -> Simulation:
    """A ready :class:`Simulation` for the named policy (default: the scripted rider).

    The profile's tuned sensitivities for ``scheme`` (its ``human.tuned`` section, written by
    ``pure-courses tune``) apply unless ``sensitivities`` gives others."""
    if profile.human is not None:
        tuned = profile.human.tuned_for(str(scheme))
        sensitivities = {
            **tuned,
            **{k: v for k, v in (sensitivities or {}).items() if v is not None},
        }
    pol = make_policy(policy, **(policy_options or {}))
    return Simulation(course, profile, pol, scheme, sensitivities, seed=seed, config=config)


def run_once(
    spec: RunSpec,
    setup: Callable[[Simulation], object] | None = None,
    config: SimConfig | None = None,
) -> ScoreCard:
    """Run ``spec`` to its end and return its score card.

    ``setup(sim)`` is called before the run to attach more observers (telemetry, recorder...);
    what it returns, unless ``None``, is called with the score card after the run (a Rerun
    sink's ``close``: the card goes into the recording).
    """
    course = resolve_course(spec.course)
    profile = load_profile(spec.rider)
    sim = build_simulation(
        course,
        profile,
        spec.scheme,
        dict(spec.sensitivities),
        spec.seed,
        spec.policy,
        dict(spec.policy_options),
        config,
    )
    keeper = ScoreKeeper.for_simulation(sim, {"key": spec.key, "policy": spec.policy})
    sim.add_observer(keeper)
    finish = setup(sim) if setup is not None else None
    sim.run()
    assert keeper.card is not None
    if finish is not None:
        finish(keeper.card)
    return keeper.card
