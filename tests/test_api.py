"""The Python API (pure_courses.api): the same runs, cards and tables as the commands."""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pytest

import pure_courses
from pure_courses import api
from pure_courses.cli import main
from pure_courses.course import Course
from pure_courses.scoring import ScoreCard as KeeperCard

ROOT = Path(__file__).resolve().parents[1]


def test_run_card_is_the_cli_json(tmp_path):
    out = tmp_path / "cli.json"
    assert main(["run", "braking", "--nu-p", "0.5", "--json", str(out), "--quiet"]) == 0
    cli = json.loads(out.read_text())
    card = pure_courses.run("braking", nu_p=0.5, json=tmp_path / "api.json")
    assert isinstance(card, KeeperCard)
    assert json.loads(json.dumps(card.to_dict())) == cli
    assert json.loads((tmp_path / "api.json").read_text()) == cli
    for key, value in cli.items():  # every --json field is an attribute
        got = getattr(card, key)
        assert json.loads(json.dumps(got, default=vars)) == value, key
    assert card.sensitivities["nu_p"] == 0.5 and card.policy == "scripted"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        card.nope  # noqa: B018
    assert "course" in dir(card)


def test_run_accepts_a_course_object_a_mapping_and_a_path():
    by_name = pure_courses.run("sideways", seed=2)
    course = pure_courses.load_course("sideways")
    assert isinstance(course, Course)
    by_object = pure_courses.run(course, seed=2)
    by_mapping = pure_courses.run(course.to_dict(), seed=2)
    by_path = pure_courses.run(ROOT / "courses" / "sideways.yaml", seed=2)
    for other in (by_object, by_mapping, by_path):
        assert other.time_s == by_name.time_s and other.score == by_name.score
    assert by_name.completed and by_name.reason == "goal"


def test_sensitivities_and_rider_change_the_run():
    slow = pure_courses.run("braking", nu_p=0.3)
    fast = pure_courses.run("braking", nu_p=0.9)
    assert slow.sensitivities["nu_p"] == 0.3 and fast.sensitivities["nu_p"] == 0.9
    assert slow.metrics["braking_distance_m"] != fast.metrics["braking_distance_m"]
    light = pure_courses.run("braking", rider=pure_courses.load_profile("light"))
    assert light.rider == "light"
    # a sensitivity the scheme does not use is ignored, as on the command line
    assert "nu" not in pure_courses.run("braking", scheme="hacs3", nu=0.2).sensitivities


@pytest.mark.parametrize(
    ("kwargs", "name", "text"),
    [
        ({"course": "no-such-course"}, "course", "shipped: braking"),
        ({"course": 3.5}, "course", "got float"),
        ({"course": "braking", "rider": "nobody"}, "rider", "did you mean"),
        ({"course": "braking", "scheme": "hacs9"}, "scheme", "valid: baseline"),
        ({"course": "braking", "nu_p": 1.5}, "nu_p", "in [0, 1]"),
        ({"course": "braking", "nu_q": 0.5}, "nu_q", "sensitivities are nu, nu_p"),
        ({"course": "braking", "seed": 1.5}, "seed", "whole number"),
        ({"course": "braking", "policy": "dancer"}, "policy", "valid values:"),
        ({"course": "braking", "policy": "keyboard"}, "key_script", "key script"),
    ],
)
def test_bad_arguments_name_the_argument(kwargs, name, text):
    with pytest.raises(api.ArgumentError) as err:
        pure_courses.run(**kwargs)
    assert str(err.value).startswith(f"{name}: ") and text in str(err.value)
    assert isinstance(err.value, ValueError) and "\n" not in str(err.value)


def test_a_bad_course_mapping_names_the_key():
    data = pure_courses.load_course("braking").to_dict()
    data["goal"]["radius"] = -1
    with pytest.raises(api.PureCoursesError, match=r"^<course mapping>: goal\.radius: "):
        pure_courses.load_course(data)


def test_batch_rows_are_the_runs_they_name():
    table = pure_courses.batch(
        courses=["braking"], sweep={"nu_p": [0.4, 0.8]}, jobs=1, output="arrow"
    )
    assert isinstance(table, pa.Table) and table.num_rows == 2
    rows = table.to_pylist()
    assert [r["nu_p"] for r in rows] == [0.4, 0.8]
    for row in rows:  # the same run through run() gives the same card
        card = pure_courses.run(row["course"], seed=row["seed"], nu_p=row["nu_p"])
        assert (row["time_s"], row["score"], row["completed"]) == (
            card.time_s,
            card.score,
            card.completed,
        )


def test_batch_returns_pandas_when_installed_else_arrow(monkeypatch):
    pytest.importorskip("pandas")
    frame = pure_courses.batch(courses="braking", jobs=1)
    assert type(frame).__module__.startswith("pandas") and list(frame["status"]) == ["ok"]
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "pandas" else real(name, *a)
    )
    assert isinstance(pure_courses.batch(courses="braking", jobs=1), pa.Table)


def test_batch_from_a_spec_mapping_a_file_and_out(tmp_path):
    spec = {"courses": ["braking"], "schemes": {"hacs3": {"nu_p": [0.5]}}, "seeds": 2}
    table = pure_courses.batch(spec, jobs=1, output="arrow", out=tmp_path / "res")
    assert table.num_rows == 2 and len(set(table.column("seed").to_pylist())) == 2
    assert (tmp_path / "res" / "results.csv").exists()
    path = tmp_path / "spec.yaml"
    path.write_text("courses: [braking]\nseeds: 1\n")
    assert pure_courses.batch(path, jobs=1, output="arrow").num_rows == 1
    with pytest.raises(api.ArgumentError, match=r"^spec: give either"):
        pure_courses.batch(spec, courses=["braking"])
    with pytest.raises(api.PureCoursesError, match=r"spec\.yaml: seeds: must be"):
        path.write_text("courses: [braking]\nseeds: 0\n")
        pure_courses.batch(path)
    with pytest.raises(api.ArgumentError, match=r"^sweep: "):
        pure_courses.batch(courses="braking", sweep="nu_x=1")
    with pytest.raises(api.ArgumentError, match=r"^courses: no-such: no such course"):
        pure_courses.batch(courses=["no-such"])
    with pytest.raises(api.ArgumentError, match=r"^output: "):
        pure_courses.batch(courses="braking", output="excel")
    with pytest.raises(api.ArgumentError, match=r"^executor: expected 'local' or 'ray'"):
        pure_courses.batch(courses="braking", executor="slurm")
    with pytest.raises(api.ArgumentError, match=r"^jobs: expected a whole number"):
        pure_courses.batch(courses="braking", jobs=0)


def test_package_batch_stays_callable_after_its_module_is_imported():
    module = importlib.import_module("pure_courses.batch")
    assert pure_courses.batch is module and callable(module)
    assert module.COLUMNS[0] == "key"


def test_generate_uses_the_course_generator_when_there_is_one():
    if importlib.util.find_spec("pure_courses.course.generate") is None:
        with pytest.raises(api.ArgumentError, match=r"^family: this install has no course gen"):
            pure_courses.generate("corridor", seed=1)
        return
    gen = importlib.import_module("pure_courses.course.generate")
    family = next(iter(gen.families()))
    a, b = pure_courses.generate(family, seed=3), pure_courses.generate(family, seed=3)
    assert isinstance(a, Course) and a == b
    with pytest.raises(api.ArgumentError, match=r"^family: unknown course family"):
        pure_courses.generate("no-such-family")


def _run_python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


@pytest.mark.slow
def test_import_stays_light_and_the_env_registers_in_either_order():
    light = _run_python(
        "import sys, pure_courses; "
        "bad = [m for m in ('gymnasium', 'pymunk', 'pygame', 'pyarrow', 'pandas', 'numpy') "
        "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)"
    )
    assert light.returncode == 0, light.stdout + light.stderr
    for order in ("import pure_courses, gymnasium", "import gymnasium, pure_courses"):
        proc = _run_python(
            f"{order}; env = gymnasium.make('pure_courses/Course-v0', course='braking'); "
            "print(env.reset(seed=0)[0].shape)"
        )
        assert proc.returncode == 0 and proc.stdout.strip() == "(43,)", proc.stderr


def _readme_python_blocks() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) >= 3
    return "\n".join(blocks)


def test_readme_python_api_examples_run():
    parser = doctest.DocTestParser()
    test = parser.get_doctest(_readme_python_blocks(), {}, "README.md", str(ROOT / "README.md"), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted >= 10 and result.failed == 0


@pytest.mark.parametrize("module", ["pure_courses.api", "pure_courses.env"])
def test_docstring_examples_run(module):
    result = doctest.testmod(
        importlib.import_module(module),
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
    )
    assert result.attempted >= 5 and result.failed == 0


@pytest.mark.slow
def test_run_outputs_record_and_snapshot_as_the_cli_does(tmp_path):
    rec, png, out = tmp_path / "run.rec", tmp_path / "end.png", tmp_path / "replay.json"
    card = pure_courses.run("braking", nu_p=0.7, record=rec, snapshot=[f"t=end:{png}"])
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"
    assert main(["replay", str(rec), "--json", str(out)]) == 0  # the recording is the same run
    replayed = json.loads(out.read_text())
    assert (replayed["time_s"], replayed["score"], replayed["reason"]) == (
        card.time_s,
        card.score,
        card.reason,
    )
