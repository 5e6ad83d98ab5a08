"""The batch spec file (``pure-courses batch SPEC.yaml``) as a pydantic model."""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import Field, field_validator, model_validator

from pure_courses.config.base import Section, bounded, describe_value, fault, field, items

__all__ = ["BatchFile"]

MAX_VALUES = 1000  # per sensitivity grid
MAX_SEEDS = 10_000


def _listed(value: Any) -> Any:
    return [value] if isinstance(value, str) else value


class BatchFile(Section):
    """What to run: courses × riders × schemes (with sensitivity grids) × seeds."""

    WHAT: ClassVar[str] = "a mapping with courses, riders, schemes, seeds"
    courses: tuple[str, ...] = items(
        "Course files, globs or shipped names (relative paths: next to the spec).",
        "course files or globs",
        ...,
        max_items=1000,
        min_items=1,
    )
    riders: tuple[str, ...] = items(
        "Rider profile names or files.",
        "rider profiles",
        ("nominal",),
        max_items=1000,
        min_items=1,
    )
    schemes: dict[str, dict[str, tuple[bounded("", 0.0, 1.0), ...]]] = Field(
        {"hacs3": {}},
        description="Scheme -> {sensitivity: [values in 0..1]}, or a list of scheme names.",
        max_length=20,
        min_length=1,
    )
    seeds: int = Field(
        1, strict=True, ge=1, le=MAX_SEEDS, description="Seeds per configuration (derived)."
    )
    policy: str | dict[str, Any] = field(
        "Rider policy: a name, a policy file, or {name: NAME, option: value...}.", "scripted"
    )

    @field_validator("courses", "riders", mode="before")
    @classmethod
    def _one_or_many(cls, value: Any) -> Any:
        return _listed(value)

    @field_validator("schemes", mode="before")
    @classmethod
    def _grids(cls, value: Any) -> Any:
        if isinstance(value, list):
            bad = next((i for i, v in enumerate(value) if not isinstance(v, str)), None)
            if bad is not None:
                raise fault(
                    f"a list of schemes holds names, got {describe_value(value[bad])}", f"[{bad}]"
                )
            return {name: {} for name in value}
        if not isinstance(value, dict):
            raise fault(
                "expected a mapping scheme -> {sensitivity: [values]} or a list of scheme "
                f"names, got {describe_value(value)}"
            )
        out = {}
        for name, grid in value.items():
            if grid is None:
                grid = {}
            if not isinstance(grid, dict):
                raise fault(
                    f"expected a mapping sensitivity -> [values], got {describe_value(grid)}",
                    str(name),
                )
            out[name] = {k: [v] if not isinstance(v, list) else v for k, v in grid.items()}
        return out

    @field_validator("policy", mode="before")
    @classmethod
    def _policy(cls, value: Any) -> Any:
        if not isinstance(value, str | dict):
            raise fault(
                f"expected a policy name or {{name: NAME, options...}}, got {describe_value(value)}"
            )
        return value

    @model_validator(mode="after")
    def _schemes_and_values(self) -> BatchFile:
        from pure_courses.control.schemes import SchemeError, run_sensitivities

        for scheme, grid in self.schemes.items():
            try:
                takes = run_sensitivities(scheme)
            except SchemeError as err:
                raise fault(str(err), f"schemes.{scheme}") from None
            for name, values in grid.items():
                where = f"schemes.{scheme}.{name}"
                if name not in takes:
                    raise fault(
                        f"{scheme} has no sensitivity {name!r} (it uses: {', '.join(takes)})",
                        where,
                    )
                if not values:
                    raise fault("has no values; give at least one (or drop the key)", where)
                if len(values) > MAX_VALUES:
                    raise fault(f"has {len(values)} values; at most {MAX_VALUES}", where)
        return self
