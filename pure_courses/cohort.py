"""Cohort files (``cohorts/*.yaml``): the individuals of a study, each turned into a rider profile.

A cohort lists individuals (sex, age, mass, height, group, experience, torso range of motion and
strength, seed). :func:`load_cohort` validates a file with a pydantic model and refuses any fault
with one line ``FILE: key.path: message (line N)``; :meth:`Individual.profile` builds the rider
profile an individual rides with: the shipped profile of the same group and experience
(``rider_models/<ab|mwcu>-<novice|experienced>.yaml``: habits, rates, gains, sensitivities) with
the individual's body put in (mass, height, sagittal ROM split forward/backward in the template's
proportion, frontal range scaled alike, torso torque = strength; τ_p,ref derived) and the visual
reaction time slowed with age (:func:`~pure_courses.body.human.age_reaction_s`).

Format::

    name: novice-abi
    description: six able-bodied novices (three women, three men)
    individuals:
      - {id: abi-1, sex: female, age_y: 24, mass_kg: 55, height_m: 1.62, group: able_bodied,
         experience: novice, torso_rom_deg: 34, torso_strength_nm: 60, seed: 11}
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pure_courses.body.human import age_reaction_s, derive_braking
from pure_courses.body.load import load_profile, parse_profile
from pure_courses.body.profile import RiderProfile
from pure_courses.errors import ConfigError, read_text

__all__ = [
    "Cohort",
    "Individual",
    "group_summary",
    "group_table",
    "load_cohort",
    "load_cohorts",
    "write_profiles",
]

TEMPLATES = {
    ("able_bodied", "novice"): "ab-novice",
    ("able_bodied", "experienced"): "ab-experienced",
    ("manual_wheelchair_user", "novice"): "mwcu-novice",
    ("manual_wheelchair_user", "experienced"): "mwcu-experienced",
}


class Individual(BaseModel):
    """One person of a cohort (SI units, angles in degrees as in profiles)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(min_length=1, description="unique within the cohort; names the profile")
    sex: Literal["female", "male"]
    age_y: float = Field(ge=10, le=100, description="[y]")
    mass_kg: float = Field(ge=30, le=200, description="[kg]")
    height_m: float = Field(ge=1.0, le=2.2, description="[m]")
    group: Literal["able_bodied", "manual_wheelchair_user"]
    experience: Literal["novice", "experienced"]
    torso_rom_deg: float = Field(gt=2, le=120, description="sagittal ROM, forward + backward [deg]")
    torso_strength_nm: float = Field(gt=0, le=500, description="maximum hip torque [N m]")
    seed: int = Field(ge=0, description="seeds this individual's runs")

    def template(self) -> RiderProfile:
        """The shipped profile of this individual's group and experience."""
        return load_profile(TEMPLATES[self.group, self.experience])

    def profile(self) -> RiderProfile:
        """The rider profile this individual rides with (see the module docstring)."""
        base = self.template()
        d = base.to_dict()
        d.pop("tau_p_ref_nm", None)  # derived again from the individual's body
        t = d["torso"]
        rom0 = t["lean_forward_deg"] + t["lean_backward_deg"]
        k = self.torso_rom_deg / rom0
        t.update(
            lean_forward_deg=t["lean_forward_deg"] * k,
            lean_backward_deg=t["lean_backward_deg"] * k,
            lean_side_deg=t["lean_side_deg"] * k,
            max_torque_nm=self.torso_strength_nm,
        )
        braking = derive_braking(self.group, self.experience)
        reaction = braking.light_reaction_s + age_reaction_s(self.age_y)
        human = dict(d.get("human") or {})
        human["light_reaction_s"] = round(reaction, 6)
        d.update(
            name=self.id,
            description=f"{self.sex}, {self.age_y:g} y (cohort individual; template {base.name})",
            mass_kg=self.mass_kg,
            height_m=self.height_m,
            human=human,
        )
        text = yaml.safe_dump(d, sort_keys=False)
        return replace(parse_profile(d, source=f"<cohort {self.id}>"), source_text=text)


class Cohort(BaseModel):
    """A named list of individuals."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1)
    description: str = ""
    individuals: list[Individual] = Field(min_length=1)
    source: str = Field(default="<string>", exclude=True)

    @model_validator(mode="after")
    def _unique_ids(self) -> Cohort:
        seen: set[str] = set()
        for i, ind in enumerate(self.individuals):
            if ind.id in seen:
                raise ValueError(f"individuals[{i}].id: duplicate id {ind.id!r}")
            seen.add(ind.id)
        return self


def _line_of(root: yaml.Node | None, loc: tuple) -> int | None:
    node = root
    line = None
    for part in loc:
        if isinstance(node, yaml.MappingNode):
            hit = [(k, v) for k, v in node.value if k.value == str(part)]
            if not hit:
                break
            line = hit[0][0].start_mark.line + 1
            node = hit[0][1]
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int):
            if part >= len(node.value):
                break
            node = node.value[part]
            line = node.start_mark.line + 1
        else:
            break
    return line


def _path(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def load_cohort(path: str | Path) -> Cohort:
    """Read and validate a cohort file; one-line :class:`ConfigError` on any fault."""
    source = str(path)
    text = read_text(path, "a cohort file")
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" (line {mark.line + 1})" if mark else ""
        raise ConfigError(source, "", f"YAML syntax error: {exc.problem}{where}") from None
    if not isinstance(data, dict):
        raise ConfigError(source, "", "expected a mapping with name, description, individuals")
    try:
        cohort = Cohort.model_validate({**data, "source": source})
    except ValidationError as err:
        e = err.errors()[0]
        loc = tuple(e["loc"])
        msg = e["msg"]
        if e["type"] == "value_error" and ": duplicate id" in msg:
            key, _, msg = msg.removeprefix("Value error, ").partition(": ")
            loc = ("individuals", int(key.split("[")[1].split("]")[0]), "id")
        elif e["type"] == "missing":
            msg = "missing required key"
        elif msg.startswith("Input should be"):
            msg = msg.replace("Input should be", "must be", 1)
        elif e["type"] == "extra_forbidden":
            fields = ", ".join(
                Individual.model_fields
                if "individuals" in loc
                else ("name", "description", "individuals")
            )
            msg = f"unknown key; valid keys: {fields}"
        line = _line_of(root, loc)
        suffix = f" (line {line})" if line else ""
        raise ConfigError(source, _path(loc), f"{msg}{suffix}") from None
    return cohort


def load_cohorts(paths: list[str]) -> list[Cohort]:
    """Several cohort files; ids must be unique across them."""
    cohorts = [load_cohort(p) for p in paths]
    seen: dict[str, str] = {}
    for c in cohorts:
        for ind in c.individuals:
            if ind.id in seen and seen[ind.id] != c.source:
                raise ConfigError(c.source, "individuals.id", f"{ind.id!r} also in {seen[ind.id]}")
            seen[ind.id] = c.source
    return cohorts


def write_profiles(paths: list[str], directory: str | Path) -> tuple[str, ...]:
    """Write each individual's profile to ``directory/<id>.yaml`` (what batch runs read)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    out = []
    for cohort in load_cohorts(paths):
        for ind in cohort.individuals:
            path = directory / f"{ind.id}.yaml"
            path.write_text(yaml.safe_dump(ind.profile().to_dict(), sort_keys=False))
            out.append(str(path))
    return tuple(out)


def group_summary(rows: list[dict]) -> list[dict]:
    """Per group and experience: runs, completion rate, mean infractions, mean score."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        if r.get("status") == "ok":
            groups.setdefault((r["group"], r["experience"]), []).append(r)
    out = []
    for (group, experience), rs in sorted(groups.items()):
        done = [str(r["completed"]) == "True" for r in rs]
        out.append(
            {
                "group": group,
                "experience": experience,
                "runs": len(rs),
                "completion_rate": sum(done) / len(rs),
                "mean_infractions": sum(float(r["infractions"]) for r in rs) / len(rs),
                "mean_score": sum(float(r["score"]) for r in rs) / len(rs),
            }
        )
    return out


def group_table(rows: list[dict]):
    """The per-group summary as a rich table."""
    from rich.table import Table

    table = Table(title="per group")
    for col in ("group", "experience", "runs", "completed", "infractions", "score"):
        table.add_column(col, justify="left" if col in ("group", "experience") else "right")
    for s in group_summary(rows):
        table.add_row(
            s["group"],
            s["experience"],
            str(s["runs"]),
            f"{100 * s['completion_rate']:.0f} %",
            f"{s['mean_infractions']:.2f}",
            f"{s['mean_score']:.1f}",
        )
    return table
