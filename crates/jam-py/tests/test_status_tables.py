"""docs/status_tables.py's significance column and its "resolved only"
combined error, on synthetic quantities whose answers are worked by hand."""
import math
import pathlib
import sys

import pytest

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
sys.path.insert(0, str(DOCS))
from status_tables import RESOLVED, exponent_rows, significance  # noqa: E402


def quantity(systematic, error=0.01):
    return {"name": "1/z", "value": 0.3, "error": error, "systematic": systematic,
            "rates": [1e-3, 1e-4], "paper": 0.27}


def shifts(minus, plus, systematic):
    """start-significance.json's entry: (change, error) at -50 % and +50 %."""
    return [{"name": "1/z", "systematic": systematic,
             "changes": [None if c is None else {"shift": s, "change": c[0], "error": c[1]}
                         for s, c in ((-0.5, minus), (0.5, plus))]}]


def cells(row):
    return [c.strip() for c in row.strip("|").split("|")]


def test_significance_is_the_larger_change_over_its_own_error():
    # The -50 % side has the larger error but the smaller change: the
    # systematic is the +50 % change, 0.09, over its own error 0.03.
    q = quantity(0.09)
    assert significance(q, shifts((-0.02, 0.05), (0.09, 0.03), 0.09)) == pytest.approx(3.0)
    # A side without a fit does not count.
    assert significance(q, shifts(None, (-0.09, 0.06), 0.09)) == pytest.approx(1.5)


def test_a_stale_significance_file_is_an_error():
    with pytest.raises(SystemExit, match="start-significance.json"):
        significance(quantity(0.09), shifts((-0.02, 0.05), (0.08, 0.03), 0.08))


@pytest.mark.parametrize("error, counted", [(0.03, True), (0.06, False)])
def test_resolved_only_counts_a_systematic_above_the_threshold(error, counted):
    q = quantity(0.09, error=0.01)
    row = cells(exponent_rows([q], shifts((0.01, 0.05), (0.09, error), 0.09))[0])
    assert float(row[3]) == pytest.approx(math.hypot(0.01, 0.09), abs=1e-4)
    assert float(row[5]) == pytest.approx(0.09 / error, abs=0.05)
    expected = math.hypot(0.01, 0.09) if counted else 0.01
    assert (0.09 / error > RESOLVED) == counted
    assert float(row[6].split()[0]) == pytest.approx(expected, abs=1e-4)
    assert row[6].endswith("(met)" if expected <= 0.02 else "(not met)")


def test_core_seconds_per_unit_is_steps_over_the_median_speed(tmp_path, monkeypatch):
    import json
    import status_tables
    d = tmp_path / "data" / "chain-65536" / "rate-x"
    d.mkdir(parents=True)
    # Four runs of 1000 particles, 1 / (1e-3 * 0.2) = 5000 steps a unit:
    # per core 2e7 ("a", 4e7 on two threads), 1e7, 3e7 and a run paused
    # most of its session (100, an outlier the median ignores). The median
    # per core, 1.5e7, gives 5e6 / 1.5e7 = 1/3 s a unit.
    for name, speed, threads in [("a", 4e7, 2), ("b", 1e7, 1), ("c", 100.0, 1), ("d", 3e7, 1)]:
        (d / f"run-rate-x-{name}.json").write_text(json.dumps({
            "threads": threads, "timing": {"particle_steps_per_s": speed},
            "config": {"n": 1000, "rate": 1e-3, "dt": 0.2}}))
    # A run still going when pooled: no timing, left out.
    (d / "run-rate-x-e.json").write_text(json.dumps({
        "threads": 1, "config": {"n": 1000, "rate": 1e-3, "dt": 0.2}}))
    monkeypatch.setattr(status_tables, "HERE", str(tmp_path))
    assert status_tables.core_seconds_per_unit("rate-x") == pytest.approx(1 / 3)


def test_cost_is_the_squared_ratio_times_the_strain(monkeypatch):
    import status_tables
    # Statistical error 0.04 against the target 0.02: four times the strain,
    # so 30 and 60 more units at one and two core-hours a unit, 150 hours.
    unit = {"r1": 3600.0, "r2": 7200.0}
    monkeypatch.setattr(status_tables, "core_seconds_per_unit", unit.get)
    q = {"name": "1/z", "value": 0.3, "error": 0.04, "systematic": 0.0,
         "rates": [1e-3, 1e-4], "paper": 0.27}
    rates = [{"rate": 1e-3, "run": "r1", "strain_sampled": 10.0},
             {"rate": 1e-4, "run": "r2", "strain_sampled": 20.0}]
    row = cells(status_tables.cost_rows([q], rates)[0])
    assert row[2] == "4.00"
    assert row[3] == "30, 60; 150.0"
    # Just above the target: the factor 1.004 is not "1.00", and the units
    # are 0.04 and 0.08 (0.2 core-hours), not zeros.
    q["error"] = 0.02004
    row = cells(status_tables.cost_rows([q], rates)[0])
    assert row[2] == "1.004" and row[3] == "0.04, 0.08; 0.2"
    q["error"] = 0.01
    row = cells(status_tables.cost_rows([q], rates)[0])
    assert row[2] == "0.25 (met)" and row[3] == "—"


def test_leverage_is_the_weighted_slope_error_with_one_rate_sharpened(monkeypatch):
    """One core-hour at a rate shrinks that rate's error by sqrt(S / (S + dS));
    the cut is checked against the closed form of a weighted log-log slope,
    sigma_a = 1 / sqrt(sum w (ln x - mean_w)^2) with w = (y / sigma)^2."""
    import status_tables

    # Three rates; one strain unit costs 36, 360 and 3600 core-seconds, so
    # a core-hour buys 100, 10 and 1 units.
    cost = {"a": 36.0, "b": 360.0, "c": 3600.0}
    monkeypatch.setattr(status_tables, "core_seconds_per_unit", lambda run: cost[run])
    rates = [{"rate": r, "run": run, "strain_sampled": 100.0, "xi": y, "xi_error": e}
             for r, run, y, e in ((1e-3, "a", 2.0, 0.1), (1e-4, "b", 4.0, 0.3), (1e-5, "c", 8.0, 0.8))]
    q = {"name": "1/z", "value": 0.3, "error": 0.0123, "rates": [1e-3, 1e-4, 1e-5]}

    def closed_form(sig):
        x = [math.log(r["rate"]) for r in rates]
        w = [(r["xi"] / s) ** 2 for r, s in zip(rates, sig)]
        mean = sum(wi * xi for wi, xi in zip(w, x)) / sum(w)
        return 1 / math.sqrt(sum(wi * (xi - mean) ** 2 for wi, xi in zip(w, x)))

    base = [r["xi_error"] for r in rates]
    want = []
    for i, more in enumerate((100.0, 10.0, 1.0)):
        sig = list(base)
        sig[i] *= math.sqrt(100.0 / (100.0 + more))
        want.append(-100 * (1 - closed_form(sig) / closed_form(base)))
    (row,) = status_tables.leverage_rows([q], rates)
    c = cells(row)
    assert c[:2] == ["1/z", "0.0123"]
    got = [float(x.split(" %")[0]) for x in c[2:]]
    assert got == pytest.approx(want, abs=0.051)
    assert [x.split("(")[1] for x in c[2:]] == ["100 units)", "10 units)", "1 units)"]
    # The cheap, well-measured end gains most here; the cut is a real cut.
    assert got[0] < got[2] < 0
