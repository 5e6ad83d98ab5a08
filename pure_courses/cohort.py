"""Cohort files (``cohorts/*.yaml``): the individuals of a study, each turned into a rider profile.

A cohort lists individuals (sex, age, mass, height, group, experience, torso range of motion and
strength, seed). :func:`load_cohort` reads a file through the configuration layer
(:mod:`pure_courses.config.cohort`), refusing any fault with one line ``FILE: key.path: message
(line N)``; :meth:`Individual.profile` builds the rider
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

from pathlib import Path

import yaml

from pure_courses.config.base import validate
from pure_courses.config.cohort import CohortFile, IndividualFile
from pure_courses.config.kinds import read_document, require_content
from pure_courses.errors import ConfigError

__all__ = [
    "Cohort",
    "Individual",
    "group_summary",
    "group_table",
    "load_cohort",
    "load_cohorts",
    "write_profiles",
]

Cohort = CohortFile  # the models live in the configuration layer
Individual = IndividualFile


def load_cohort(path: str | Path) -> Cohort:
    """Read and validate a cohort file; one-line :class:`ConfigError` on any fault."""
    doc = read_document(path, "a cohort file")
    require_content(doc, "expected a cohort mapping with name, description, individuals")
    cohort = validate(CohortFile, doc)
    cohort._source = str(path)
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
