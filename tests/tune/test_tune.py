"""`pure-courses tune`: optuna search of a scheme's sensitivities for one rider."""

from __future__ import annotations

import pytest
import yaml

from pure_courses.body import load_profile
from pure_courses.cli import main
from pure_courses.tune import mean_score, tune


def _poorly_set_rider(tmp_path):
    d = load_profile("mwcu-novice").to_dict()
    d["name"] = "mwcu-untuned"
    d["sensitivities"].update(nu_p=0.6, nu_i=0.9, nu_z=0.05)  # integral too high, spin too low
    path = tmp_path / "mwcu-untuned.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    return path


@pytest.mark.slow
def test_tune_improves_the_mean_score_on_courses_it_did_not_tune_on(tmp_path):
    rider = _poorly_set_rider(tmp_path)
    out = tmp_path / "t" / "tuned.yaml"
    r = tune(str(rider), "hacs3", ("braking", "turn-left-0.6"), trials=1, budget=10, out=out)
    assert r.best_objective >= r.default_objective
    held_out = ("turn-right-0.6", "indoor", "slalom")
    before = mean_score(load_profile(str(rider)), "hacs3", None, held_out, 2)
    tuned = load_profile(str(out))  # a run of the written profile uses human.tuned.hacs3
    after = mean_score(tuned, "hacs3", None, held_out, 2)
    assert after > before + 1.0, (before, after)
    assert out.with_suffix(".png").stat().st_size > 10_000
    # resumable: the same output continues the study up to the new budget
    again = tune(str(rider), "hacs3", ("braking", "turn-left-0.6"), trials=1, budget=12, out=out)
    assert again.trials == 12 and again.best_objective >= r.best_objective


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["nobody"], "nobody.yaml: file not found"),
        (["nominal", "--courses"], "--courses: give at least one course"),
        (["nominal", "--budget", "0"], "--budget: expected a whole number >= 1, got 0"),
        (["nominal", "--courses", "nowhere"], "nowhere: no such course"),
    ],
)
def test_tune_bad_input_is_one_line_exit_2(argv, message, tmp_path, capsys):
    assert main(["tune", *argv, "--out", str(tmp_path / "x.yaml")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
