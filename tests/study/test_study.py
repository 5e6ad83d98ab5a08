"""The braking study over schemes and sensitivities: the published orderings and trends."""

from __future__ import annotations

import csv
import itertools
import math

import pytest

from pure_courses.study.report import PUBLISHED, comparison, table_markdown, trends, write_outputs

pytestmark = pytest.mark.slow  # the whole study (CasADi solves over the scheme grid)


def _J(study, scheme):
    return [r.J for r in study.for_scheme(scheme)]


def test_coarse_grid_already_orders_the_schemes(coarse_study):
    """4 nodes per second, nu in {0, 0.5, 1}: HACS-1's best J is below both HICS's best J."""
    assert len(coarse_study.results) == 9
    assert all(r.feasible for r in coarse_study.results)
    best = {s: coarse_study.best(s).J for s in ("hics1", "hics2", "hacs1")}
    assert best["hacs1"] < best["hics1"]
    assert best["hacs1"] < best["hics2"]


def test_full_study_shape_and_identities(full_study):
    assert [r.scheme for r in full_study.results] == ["hics1"] * 11 + ["hics2"] * 11 + [
        "hacs1"
    ] * 11
    assert all(r.feasible for r in full_study.results)
    j1, j2, ja = (_J(full_study, s) for s in ("hics1", "hics2", "hacs1"))
    # HICS1(0) = HICS2(0) and HICS1(1) = HACS1(0) = baseline, inside the sweep too.
    assert j1[0] == pytest.approx(j2[0], rel=1e-6)
    assert j1[-1] == pytest.approx(ja[0], rel=1e-6)


def test_hacs1_J_falls_steadily_with_nu_p(full_study):
    ja = _J(full_study, "hacs1")
    assert all(b <= a + 1e-6 for a, b in itertools.pairwise(ja))
    assert ja[-1] < 0.6 * ja[0]  # and substantially


def test_hics1_J_dips_then_rises(full_study):
    """An interior minimum in nu: the device's speed resistance helps braking but costs cruise
    lean. In our model the minimum sits high (nu = 0.8-0.9) and is shallow, but J rises
    clearly past it."""
    j1 = _J(full_study, "hics1")
    k = min(range(11), key=j1.__getitem__)
    assert 0 < k < 10
    assert j1[0] > j1[k] and j1[-1] > j1[k] + 1e-3
    assert trends(full_study).hics1_interior_minimum


def test_hacs1_best_is_best_on_every_metric(full_study):
    """HACS-1's best condition has the smallest J, torso ROM, interaction moment, braking
    distance and time of the three schemes' best conditions."""
    h = full_study.best("hacs1")
    for other in ("hics1", "hics2"):
        o = full_study.best(other)
        for metric in PUBLISHED:
            assert getattr(h, metric) < getattr(o, metric), (metric, other)
    assert trends(full_study).hacs1_best_everywhere


def test_hics2_is_reported_not_asserted(full_study):
    """HICS-2's trends (published: dip then rise, infeasible at high nu) are computed and
    written to the table whatever they are. In our model HICS-2's effective speed gain
    nu (phi_dot / phi_dot_max) k3 is at most 0.7 nu k3 during the stop, so over nu in [0, 1]
    its J only falls and every condition is feasible (its dip lies beyond nu = 1)."""
    tr = trends(full_study)
    assert isinstance(tr.hics2_interior_minimum, bool)
    assert isinstance(tr.hics2_infeasible_at_high_nu, bool)
    table = table_markdown(full_study)
    assert "HICS-2: infeasible at high ν" in table
    assert "HICS-2: J dips then rises" in table
    # The table says how its J is normalised and by how much it differs from the published J.
    assert "How J is normalised here" in table and "raw J, not divided" in table
    ratio = full_study.best("hics1").J / 0.064
    assert f"HICS-1 {ratio:.1f}×" in table


def test_comparison_ratios(full_study):
    comp = comparison(full_study)
    ref = full_study.best("hics1")
    hacs = comp["J"]["hacs1"]
    assert hacs["ratio"] == pytest.approx(full_study.best("hacs1").J / ref.J)
    assert hacs["published_ratio"] == pytest.approx(0.039 / 0.064)
    assert comp["rom_deg"]["hics1"]["ratio"] == pytest.approx(1.0)


@pytest.mark.slow
def test_outputs_are_written(full_study, tmp_path):
    paths = write_outputs(full_study, tmp_path / "out")
    assert [p.name for p in paths] == ["conditions.csv", "table.md", "sweep.png"]
    with paths[0].open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 33
    assert {
        "scheme",
        "nu",
        "feasible",
        "J",
        "rom_deg",
        "max_tau_p_nm",
        "braking_distance_m",
        "braking_time_s",
        "status",
        "solve_time_s",
    } <= set(rows[0])
    assert all(math.isfinite(float(r["J"])) for r in rows)
    table = paths[1].read_text()
    for value in ("0.064", "0.039", "14.9", "9.3", "0.78", "0.61"):
        assert value in table
    assert "Friction off" in table and "TES" in table
    png = paths[2].read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
