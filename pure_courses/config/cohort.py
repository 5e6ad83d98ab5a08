"""The cohort file (``cohorts/*.yaml``, format in cohorts/README.md) as pydantic models.

A cohort lists the individuals of a study; :mod:`pure_courses.cohort` turns each into the rider
profile it rides with.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import model_validator

from pure_courses.config.base import Section, fault, field, items, number, text

__all__ = ["MAX_INDIVIDUALS", "CohortFile", "IndividualFile"]

MAX_INDIVIDUALS = 1000


class IndividualFile(Section):
    """One person of a cohort."""

    id: str = text(
        "Unique within the cohorts of a study; names the profile.", nonempty=True, max_length=100
    )
    sex: Literal["female", "male"] = field("Sex.")
    age_y: float = number("y", "Age, years.", ge=10.0, le=100.0)
    mass_kg: float = number("kg", "Body mass, kg.", ge=30.0, le=200.0)
    height_m: float = number("m", "Body height, m.", ge=1.0, le=2.2)
    group: Literal["able_bodied", "manual_wheelchair_user"] = field("Rider group.")
    experience: Literal["novice", "experienced"] = field("Riding experience.")
    torso_rom_deg: float = number(
        "deg", "Sagittal torso range of motion, forward + backward, deg.", gt=2.0, le=120.0
    )
    torso_strength_nm: float = number("N m", "Maximum hip torque, N m.", gt=0.0, le=500.0)
    seed: int = number("", "Seeds this individual's runs.", ge=0, le=2**63 - 1)


class CohortFile(Section):
    """A named list of individuals."""

    WHAT: ClassVar[str] = "a cohort mapping with name, description, individuals"
    name: str = text("Cohort name.", nonempty=True, max_length=200)
    description: str = text("Free text.", "")
    individuals: tuple[IndividualFile, ...] = items(
        "The individuals.", "individual", max_items=MAX_INDIVIDUALS, min_items=1
    )

    @model_validator(mode="after")
    def _unique_ids(self) -> CohortFile:
        seen: set[str] = set()
        for i, ind in enumerate(self.individuals):
            if ind.id in seen:
                raise fault(f"duplicate id {ind.id!r}", f"individuals[{i}].id")
            seen.add(ind.id)
        return self
