"""The batch summary (table, summary.md) and scores.png from known rows (SPEC §12, issue 19)."""

import io

import matplotlib.image as mpimg
import pytest
from rich.console import Console

from pure_courses.paths import courses_dir
from pure_courses.report import (
    print_wide,
    summary_markdown,
    summary_rows,
    summary_table,
    swept_keys,
    write_summary,
)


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


def _printed(table, width: int) -> list[str]:
    console = Console(file=io.StringIO(), width=width)
    print_wide(console, table)
    return console.file.getvalue().splitlines()


def test_the_default_batchs_compact_table_fits_80_columns():
    # The main job's table (every shipped course, one rider, one scheme) read at 80 columns:
    # nothing wraps, no name cut, the shared rider and scheme in the title.
    names = sorted(p.stem for p in courses_dir().glob("*.yaml"))
    rows = [{**row("nominal", "hacs3", 100.0), "course": c, "key": c} for c in names]
    lines = _printed(summary_table(rows, "batch summary (out)", compact=True), 80)
    assert max(len(line) for line in lines) <= 80
    assert "rider nominal" in lines[0] and "scheme hacs3" in lines[0]
    for c in names:
        assert any(line.split()[:1] == [c] for line in lines), c
    assert sum("100.0 ± 0.0" in line for line in lines) == len(names)


def test_compact_table_names_failures_and_keeps_what_differs():
    lines = _printed(summary_table(ROWS, compact=True), 80)
    header = next(line for line in lines if "course" in line)
    assert "rider" in header and "nu_p" in header and "scheme" not in header  # one scheme
    text = "\n".join(lines)
    assert "fall 1" in text and "timeout 1" in text and "error 1" in text
    assert "85.0 ± 7.1" in text  # the same groups and decimals as the full table


def test_a_table_wider_than_the_console_is_printed_whole():
    lines = _printed(summary_table(ROWS, compact=True), 40)  # narrower than the table: not squashed
    assert max(len(line) for line in lines) > 40
    assert any("nominal" in line and "85.0 ± 7.1" in line for line in lines)
