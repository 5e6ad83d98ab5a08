"""The batch summary (table, summary.md) and scores.png from known rows (SPEC §12, issue 19)."""

import matplotlib.image as mpimg
import pytest

from pure_courses.report import summary_markdown, summary_rows, swept_keys, write_summary


def row(rider, scheme, score, status="completed", time_s=10.0, **sens):
    return {
        "key": f"{rider}|{scheme}|{sens}|{score}",
        "course": "slalom",
        "rider": rider,
        "scheme": scheme,
        "status": "ok",
        "run_status": status,
        "completed": str(status == "completed"),
        "score": str(score),
        "time_s": str(time_s),
        **{k: str(sens.get(k, "")) for k in ("nu", "nu_p", "nu_i", "nu_z")},
    }


ROWS = [
    # nominal: nu_p swept 0.2 / 0.6, two seeds each; its nu_i (0.1) is fixed.
    row("nominal", "hacs1", 80.0, time_s=10.0, nu_p=0.2, nu_i=0.1),
    row("nominal", "hacs1", 90.0, time_s=12.0, nu_p=0.2, nu_i=0.1),
    row("nominal", "hacs1", 35.0, "fall", time_s=4.0, nu_p=0.6, nu_i=0.1),
    row("nominal", "hacs1", 60.0, time_s=11.0, nu_p=0.6, nu_i=0.1),
    # novice: another nu_i from its profile, a key that differs only between riders.
    row("novice", "hacs1", 50.0, "timeout", time_s=30.0, nu_p=0.2, nu_i=0.3),
    row("novice", "hacs1", 70.0, time_s=20.0, nu_p=0.2, nu_i=0.3),
    {**row("novice", "hacs1", 0.0, nu_p=0.6, nu_i=0.3), "status": "error", "score": ""},
]


def test_groups_by_rider_and_swept_keys_only():
    assert swept_keys(ROWS) == ["nu_p"]  # nu_i differs between riders only: not swept
    out = summary_rows(ROWS)
    assert [(s["rider"], s["nu_p"]) for s in out] == [
        ("nominal", 0.2),
        ("nominal", 0.6),
        ("novice", 0.2),
        ("novice", 0.6),
    ]
    a, b, c, d = out
    assert a["runs"] == 2 and a["completion_rate"] == 1.0
    assert a["score_mean"] == pytest.approx(85.0)
    assert a["score_sd"] == pytest.approx(7.0711, abs=1e-4)  # sample sd of 80, 90
    assert a["time_mean_s"] == pytest.approx(11.0)
    assert b["fall"] == 1 and b["completion_rate"] == 0.5 and b["score_min"] == 35.0
    assert b["time_mean_s"] == pytest.approx(11.0)  # completed runs only, not the fall's 4 s
    assert c["timeout"] == 1 and c["time_mean_s"] == pytest.approx(20.0)
    assert d["errors"] == 1 and d["score_mean"] is None


@pytest.mark.slow
def test_markdown_has_fixed_decimals_and_units(tmp_path):
    text = summary_markdown(ROWS)
    header = next(line for line in text.splitlines() if line.startswith("| course"))
    for col in ("rider", "nu_p", "fall", "timeout", "score mean ± sd", "time [s] mean ± sd"):
        assert col in header
    assert "| 85.0 ± 7.1 |" in text and "| 0.20 |" in text and "11.00 ± 1.41" in text
    paths = write_summary(ROWS, tmp_path, "test")
    assert paths["md"].read_text() == summary_markdown(ROWS, "test")
    assert "85.0 ± 7.1" in paths["txt"].read_text()
    image = mpimg.imread(paths["png"])
    assert image.shape[1] > 600  # one panel (nu_p) and the legend


@pytest.mark.slow
def test_two_swept_keys_give_two_panels(tmp_path):
    rows = [row("nominal", "hacs3", 50 + 10 * p + i, nu_p=p / 4, nu_i=i / 10)
            for p in range(3) for i in range(2)]  # fmt: skip
    assert swept_keys(rows) == ["nu_p", "nu_i"]
    one = mpimg.imread(write_summary(ROWS, tmp_path, "a")["png"])
    two = mpimg.imread(write_summary(rows, tmp_path, "b")["png"])
    assert two.shape[1] > one.shape[1] * 1.4  # a panel per swept key
