"""The configuration layer: the bounded reader, the schemas, and one vocabulary for every kind."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

from pure_courses import cli
from pure_courses.config.reader import MAX_FILE_BYTES, parse_yaml
from pure_courses.config.schemas import KINDS, json_schema, schema_text
from pure_courses.errors import ConfigError
from pure_courses.paths import repo_root

ROOT = repo_root()
SHIPPED = {
    "course": sorted((ROOT / "courses").glob("*.yaml")),
    "profile": sorted((ROOT / "rider_models").glob("*.yaml")),
    "keys": [ROOT / "docs" / "practice-keys.yaml"],
    "drivetrain": [ROOT / "pure_courses" / "data" / "drivetrain.yaml"],
}


# --- the reader ------------------------------------------------------------------------------


def _err(text: str) -> str:
    with pytest.raises(ConfigError) as info:
        parse_yaml(text, "f.yaml")
    assert "\n" not in str(info.value)
    return str(info.value)


def test_yaml_1_2_scalars() -> None:
    doc = parse_yaml("a: 1e300\nb: yes\nc: 0x10\nd: .inf\ne: '1'\nf:\ng: 1_000\nh: True\n", "f")
    assert doc.data == {
        "a": 1e300,
        "b": "yes",
        "c": 16,
        "d": float("inf"),
        "e": "1",
        "f": None,
        "g": "1_000",
        "h": True,
    }
    assert doc.lines == {k: i + 1 for i, k in enumerate("abcdefgh")}


def test_duplicate_keys_also_on_one_line() -> None:
    assert _err("a: 1\nb: 2\na: 3\n") == "f.yaml: a: duplicate key, first at line 1 (line 3)"
    assert _err("x: {a: 1, a: 2}\n") == "f.yaml: x.a: duplicate key, first at line 1 (line 1)"


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("a: !kg 5\n", "YAML tags such as '!kg' are not accepted (line 1)"),
        ("a: !!python/object:os.system x\n", "YAML tags such as"),
        ("? [a, b]\n: 1\n", "a key must be a plain word"),
        ("a: &w [*w, *w]\n", "nested more than 32 levels deep"),
        ("a: " + "[" * 40 + "]" * 40 + "\n", "nested more than 32 levels deep"),
        ("a: 123456789012345678901234\n", "is too large"),
        ("a: 9007199254740993\n", "is too large (more than 2^53)"),
        ("a: [1,\n", "YAML syntax error"),
        ("a\x00: 1\n", "NUL bytes"),
    ],
)
def test_hostile_yaml_is_one_line(text: str, needle: str) -> None:
    assert needle in _err(text)


@pytest.mark.slow
def test_alias_bomb_is_refused_quickly() -> None:
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    text = "\n".join(lines) + "\n"  # ~1 KB that expands to 10^9 values
    assert len(text) < 2000
    assert "more than 200000 values (aliases counted at each use)" in _err(text)


def test_a_10_mb_file_is_refused_by_size(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("name: x\n" + "# padding\n" * 1_000_000, encoding="utf-8")
    assert cli.main(["validate", str(path)]) == 2
    assert cli.main(["run", str(path), "--quiet"]) == 2
    from pure_courses.config.kinds import read_text

    with pytest.raises(ConfigError, match=f"is larger than {MAX_FILE_BYTES} bytes"):
        read_text(path, "a course file")


# --- schemas ---------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_committed_schema_equals_the_generated_one(kind: str) -> None:
    committed = ROOT / "schemas" / f"{kind}.schema.json"
    assert committed.read_text(encoding="utf-8") == schema_text(kind), (
        f"regenerate with: python -m pure_courses.config.schemas schemas/ ({kind})"
    )
    jsonschema.Draft202012Validator.check_schema(json_schema(kind))


@pytest.mark.parametrize(
    ("kind", "path"),
    [(kind, p) for kind, paths in SHIPPED.items() for p in paths],
    ids=lambda v: v if isinstance(v, str) else v.name,
)
def test_shipped_yaml_points_at_its_schema_and_matches_it(kind: str, path: Path) -> None:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    match = re.fullmatch(r"# yaml-language-server: \$schema=(\S+)", first)
    assert match, first
    target = (path.parent / match.group(1)).resolve()
    assert target == (ROOT / "schemas" / f"{kind}.schema.json").resolve()
    schema = json.loads(target.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(schema).validate(yaml.safe_load(path.read_text()))


def test_every_number_in_every_schema_has_a_range() -> None:
    def numbers(node, path=""):
        if isinstance(node, dict):
            if node.get("type") in ("number", "integer"):
                yield path, node
            for k, v in node.items():
                yield from numbers(v, f"{path}/{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                yield from numbers(v, f"{path}/{i}")

    unbounded = []
    for kind in KINDS:
        for path, node in numbers(json_schema(kind)):
            low = {"minimum", "exclusiveMinimum"} & set(node)
            high = {"maximum", "exclusiveMaximum"} & set(node)
            if not (low and high):
                unbounded.append(f"{kind}{path}")
    assert unbounded == []


def test_schema_cli_prints_each_kind_and_bounds_indent(capsys) -> None:
    for kind in KINDS:
        assert cli.main(["schema", kind]) == 0
        assert json.loads(capsys.readouterr().out) == json_schema(kind)
    assert cli.main(["schema", "course", "--indent", "1000000000"]) == 2
    assert "must be between 0 and 8" in capsys.readouterr().err


def test_seed_beyond_64_bits_is_a_usage_error(capsys) -> None:
    assert cli.main(["run", "braking", "--seed", "9" * 30]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed: must be between" in err


# --- one vocabulary across kinds -------------------------------------------------------------

COURSE = (ROOT / "courses" / "hallway-forward.yaml").read_text(encoding="utf-8")
PROFILE = (ROOT / "rider_models" / "nominal.yaml").read_text(encoding="utf-8")
KEYS = "- {t: 0.5, down: w}\n- {t: 2.0, up: w}\n"
POLICY = "name: timeline\npoints: [[0, 0, 0, 0], [1, 0.1, 0, 0]]\n"
BATCH = "courses: [braking]\nseeds: 2\n"
DRIVETRAIN = (ROOT / "pure_courses" / "data" / "drivetrain.yaml").read_text(encoding="utf-8")

# kind -> (valid text, a number key line to edit "KEY: VALUE" and that key's path)
BASES = {
    "course": (COURSE, "time_limit_s", "time_limit_s"),
    # a required key of each kind, for the missing-key test
    "profile": (PROFILE, "mass_kg", "mass_kg"),
    "batch": (BATCH, "seeds", "seeds"),
    "drivetrain": (DRIVETRAIN, "ball_mass_kg", "ball_mass_kg"),
    "policy": (POLICY, "points", "points"),
    "keys": (KEYS, "t", "[0].t"),
}


def _with(kind: str, value: str) -> str:
    text, key, _ = BASES[kind]
    if kind == "keys":
        return text.replace("t: 0.5", f"t: {value}", 1)
    if kind == "policy":
        return text.replace("[1, 0.1, 0, 0]", f"[1, {value}, 0, 0]")
    return re.sub(rf"^{key}: [^#\n]*", f"{key}: {value} ", text, count=1, flags=re.MULTILINE)


def _validate(tmp_path: Path, kind: str, text: str, capsys) -> str:
    path = tmp_path / f"{kind}.yaml"
    path.write_text(text, encoding="utf-8")
    assert cli.main(["validate", "--kind", kind, str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1, err
    assert err.startswith(f"{path}: ")
    return err.strip()


KINDS_WITH_NUMBERS = sorted(BASES)


@pytest.mark.parametrize("kind", KINDS_WITH_NUMBERS)
def test_wrong_type_same_words(tmp_path, capsys, kind) -> None:
    err = _validate(tmp_path, kind, _with(kind, "'fast'"), capsys)
    pattern = r": expected a (whole )?number \([^)]*\), got string 'fast' \(line \d+\)$"
    assert re.search(pattern, err), err


@pytest.mark.parametrize("kind", KINDS_WITH_NUMBERS)
def test_not_finite_same_words(tmp_path, capsys, kind) -> None:
    for value in (".nan", ".inf", "1e999"):
        err = _validate(tmp_path, kind, _with(kind, value), capsys)
        if kind == "batch":  # seeds is a whole number: a float is the wrong type
            assert "expected a whole number" in err, err
        else:
            assert re.search(r": expected a finite number, got (nan|inf) \(line \d+\)$", err), err


@pytest.mark.parametrize("kind", KINDS_WITH_NUMBERS)
def test_out_of_range_same_words(tmp_path, capsys, kind) -> None:
    err = _validate(tmp_path, kind, _with(kind, "-1e30"), capsys)
    if kind == "batch":
        err = _validate(tmp_path, kind, _with(kind, "-5"), capsys)
    assert re.search(r": must be (between \S+ and \S+|[<>]=? \S+( and [<>]=? \S+)?)", err), err
    assert re.search(r", got -\S+ \(line \d+\)$", err), err


@pytest.mark.parametrize("kind", ["course", "profile", "batch", "drivetrain", "policy"])
def test_unknown_key_same_words(tmp_path, capsys, kind) -> None:
    text, key, _ = BASES[kind]
    typo = key[:-1] + key[-1].upper()
    bad = re.sub(rf"^{key}:", f"{typo}:", text, count=1, flags=re.MULTILINE)
    err = _validate(tmp_path, kind, bad, capsys)
    assert f": {typo}: unknown key; did you mean '{key}'? (line " in err, err


@pytest.mark.parametrize("kind", ["course", "profile", "batch", "drivetrain", "policy", "keys"])
def test_missing_key_same_words(tmp_path, capsys, kind) -> None:
    text, key, path = BASES[kind]
    if kind == "keys":
        bad = text.replace("t: 0.5, ", "")
    else:
        bad = re.sub(rf"^{key}:.*\n", "", text, count=1, flags=re.MULTILINE)
    if kind == "batch":
        path = "courses"
        bad = text.replace("courses: [braking]\n", "")
    if kind == "course":
        path = "route"
        bad = re.sub(r"^route:.*\n", "", text, count=1, flags=re.MULTILINE)
    err = _validate(tmp_path, kind, bad, capsys)
    assert f": {path}: missing required key: " in err, err


@pytest.mark.parametrize("kind", KINDS_WITH_NUMBERS)
def test_duplicate_key_same_words(tmp_path, capsys, kind) -> None:
    text, key, path = BASES[kind]
    if kind == "keys":
        bad = text.replace("{t: 0.5,", "{t: 0.5, t: 0.6,")
    else:
        bad = text + f"{key}: 1\n"
    err = _validate(tmp_path, kind, bad, capsys)
    assert re.search(rf": {re.escape(path)}: duplicate key, first at line \d+ \(line \d+\)$", err)


@pytest.mark.parametrize("kind", KINDS_WITH_NUMBERS)
def test_yaml_faults_same_words(tmp_path, capsys, kind) -> None:
    text = BASES[kind][0]
    err = _validate(tmp_path, kind, text + "bad: [1,\n", capsys)
    assert re.search(r": YAML syntax error: .* \(line \d+\)$", err), err
    err = _validate(tmp_path, kind, _with(kind, "!kg 5"), capsys)
    assert "YAML tags such as '!kg' are not accepted (line " in err, err
    err = _validate(tmp_path, kind, _with(kind, "123456789012345678901234567890"), capsys)
    assert "is too large (line " in err, err
    err = _validate(tmp_path, kind, "", capsys)
    assert f"{kind}.yaml: the file is empty; " in err, err


# --- the audit's accepted-then-broken values (issue #21, class 2) are refused up front --------

AUDIT = [
    ("course", "projected-sweep.yaml", "speed_mps: 1.7", "speed_mps: 1e-4", "speed_mps"),
    ("course", "braking.yaml", "braking_lane_m: 4.8", "braking_lane_m: 1e-300", "braking_lane_m"),
    ("course", "braking.yaml", "braking_lane_m: 4.8", "braking_lane_m: 1e300", "braking_lane_m"),
    ("course", "slalom.yaml", "time_limit_s: 120", "time_limit_s: 1e6", "time_limit_s"),
    ("profile", "nominal.yaml", "max_torque_nm: 70", "max_torque_nm: 1e-300", "max_torque_nm"),
]


@pytest.mark.parametrize(("kind", "name", "old", "new", "key"), AUDIT, ids=lambda v: str(v)[:20])
def test_audit_values_are_refused(tmp_path, capsys, kind, name, old, new, key) -> None:
    folder = "courses" if kind == "course" else "rider_models"
    text = (ROOT / folder / name).read_text(encoding="utf-8")
    assert old in text
    err = _validate(tmp_path, kind, text.replace(old, new), capsys)
    assert f"{key}: must be " in err and "(line " in err, err


@pytest.mark.slow
def test_aliased_walls_cannot_expand_to_a_million_segments(tmp_path, capsys) -> None:
    text = (ROOT / "courses" / "slalom.yaml").read_text(encoding="utf-8")
    bomb = "x0: &w0 [[0.1, 0.1], [0.2, 0.2]]\n" + "".join(
        f"x{i}: &w{i} [" + ", ".join([f"*w{i - 1}"] * 10) + "]\n" for i in range(1, 6)
    )
    err = _validate(tmp_path, "course", bomb + text, capsys)
    assert "more than 200000 values" in err or "unknown key" in err, err
    small = "name: w\narena: {min: [0, 0], max: [10, 10]}\nstart: {x: 5, y: 5}\n"
    small += "route: [[5, 5], [5, 6]]\ngoal: {center: [5, 6], radius: 0.3}\n"
    walls = "walls: [" + ", ".join(["[[0.1, 0.1], [0.1, 0.2], [0.1, 0.3]]"] * 1001) + "]\n"
    err = _validate(tmp_path, "course", small + walls, capsys)
    assert "walls: has 1001 items; at most 1000 are allowed" in err, err


@pytest.fixture(scope="module")
def recording_doc(tmp_path_factory) -> dict:
    from pure_courses.body import load_profile
    from pure_courses.course import load_course
    from pure_courses.loop.sim import Simulation
    from pure_courses.policies import make_policy
    from pure_courses.recording.record import Recorder

    path = tmp_path_factory.mktemp("rec") / "run.json"
    course = load_course(ROOT / "courses" / "hallway-forward.yaml")
    sim = Simulation(course, load_profile("nominal"), make_policy("scripted"))
    sim.add_observer(Recorder(path))
    sim.run(max_time=0.2)
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize(
    ("section", "key", "value", "pattern"),
    [
        ("sim_config", "control_hz", "fast", r"sim_config\.control_hz: expected a number \(Hz, "),
        ("sim_config", "substeps", 0, r"sim_config\.substeps: must be between 1 and 100, got 0"),
        (
            "sim_config",
            "control_hz",
            1e9,
            r"sim_config\.control_hz: must be between 10 and 5000 Hz",
        ),
        ("sim_config", "substeps", 1.5, r"sim_config\.substeps: expected a whole number \("),
        (
            "sim_config",
            "substep",
            2,
            r"sim_config\.substep: unknown key; did you mean 'substeps'\?",
        ),
        (None, "seed", "x", r"seed: expected a whole number \(between 0 and \d+\), got string 'x'"),
        (None, "scheme", "x", r"scheme: unknown scheme 'x'; valid: baseline, hics1"),
    ],
)
def test_record_faults_same_words(tmp_path, capsys, recording_doc, section, key, value, pattern):
    doc = json.loads(json.dumps(recording_doc))
    (doc[section] if section else doc)[key] = value
    path = tmp_path / "record.json"
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")
    assert cli.main(["validate", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith(f"{path}: ") and re.search(pattern, err), err
    assert re.search(r"\(line \d+\)$", err.strip()), err
