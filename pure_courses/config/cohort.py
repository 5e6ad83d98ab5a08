"""The cohort file (``cohorts/*.yaml``, format in cohorts/README.md) as pydantic models.

A cohort lists the individuals of a study; :mod:`pure_courses.cohort` turns each into the rider
profile it rides with.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import yaml
from pydantic import PrivateAttr, model_validator

from pure_courses.body.human import age_reaction_s, derive_braking
from pure_courses.body.load import load_profile, parse_profile
from pure_courses.body.profile import RiderProfile
from pure_courses.config.base import Section, fault, field, items, number, text

__all__ = ["MAX_INDIVIDUALS", "TEMPLATES", "CohortFile", "IndividualFile"]

MAX_INDIVIDUALS = 1000
TEMPLATES = {  # (group, experience) -> the shipped profile an individual starts from
    ("able_bodied", "novice"): "ab-novice",
    ("able_bodied", "experienced"): "ab-experienced",
    ("manual_wheelchair_user", "novice"): "mwcu-novice",
    ("manual_wheelchair_user", "experienced"): "mwcu-experienced",
}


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

    def template(self) -> RiderProfile:
        """The shipped profile of this individual's group and experience."""
        return load_profile(TEMPLATES[self.group, self.experience])

    def profile(self) -> RiderProfile:
        """The rider profile this individual rides with: the template with the individual's
        body put in (mass, height, sagittal ROM split forward/backward in the template's
        proportion, frontal range scaled alike, torso torque = strength, τ_p,ref derived) and
        the visual reaction time slowed with age."""
        base = self.template()
        d = base.to_dict()
        d.pop("tau_p_ref_nm", None)  # derived again from the individual's body
        t = d["torso"]
        k = self.torso_rom_deg / (t["lean_forward_deg"] + t["lean_backward_deg"])
        t.update(
            lean_forward_deg=t["lean_forward_deg"] * k,
            lean_backward_deg=t["lean_backward_deg"] * k,
            lean_side_deg=t["lean_side_deg"] * k,
            max_torque_nm=self.torso_strength_nm,
        )
        braking = derive_braking(self.group, self.experience)
        human = dict(d.get("human") or {})
        human["light_reaction_s"] = round(braking.light_reaction_s + age_reaction_s(self.age_y), 6)
        d.update(
            name=self.id,
            description=f"{self.sex}, {self.age_y:g} y (cohort individual; template {base.name})",
            mass_kg=self.mass_kg,
            height_m=self.height_m,
            human=human,
        )
        text = yaml.safe_dump(d, sort_keys=False)
        return parse_profile(d, source=f"<cohort {self.id}>", text=text)


class CohortFile(Section):
    """A named list of individuals."""

    WHAT: ClassVar[str] = "a cohort mapping with name, description, individuals"
    name: str = text("Cohort name.", nonempty=True, max_length=200)
    description: str = text("Free text.", "")
    individuals: tuple[IndividualFile, ...] = items(
        "The individuals.", "individual", max_items=MAX_INDIVIDUALS, min_items=1
    )
    _source: str = PrivateAttr("<string>")

    @property
    def source(self) -> str:
        """The file it was read from."""
        return self._source

    @model_validator(mode="after")
    def _unique_ids(self) -> CohortFile:
        seen: set[str] = set()
        for i, ind in enumerate(self.individuals):
            if ind.id in seen:
                raise fault(f"duplicate id {ind.id!r}", f"individuals[{i}].id")
            seen.add(ind.id)
        return self
