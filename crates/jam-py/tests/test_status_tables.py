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
