"""docs/exponent_history.py on synthetic reproduction.json documents whose
rows are worked by hand: which state is a new row, what a row holds, and
the combined error it prints."""
import pathlib
import sys

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
sys.path.insert(0, str(DOCS))
from exponent_history import record, same, state, table  # noqa: E402


def doc(v=0.3, strain_low=100.0, chi2=1.5):
    q = lambda name, x: {"name": name, "value": x, "error": 0.03, "systematic": 0.04,  # noqa: E731
                         "rates": [1e-3, 1e-4], "chi2_per_dof": chi2}
    return {"quantities": [q("1/z", v), q("1/z'", 0.4), {"name": "B/A exponent", "value": None},
                           {"name": "nu", "value": 1.0, "rates": [1e-2]}],
            "rates": [{"rate": 2e-3, "strain_sampled": 60.0}, {"rate": 1e-3, "strain_sampled": 60.0},
                      {"rate": 1e-4, "strain_sampled": strain_low}]}


def test_a_row_holds_the_exponents_rates_and_their_strains():
    r = state(doc(), "x")
    # 2e-3 is in "rates" but in no exponent's fit; nu's rates do not count.
    assert r["strains"] == "0.001:60 0.0001:100"
    assert float(r["1/z value"]) == 0.3 and float(r["1/z' chi2/dof"]) == 1.5
    assert r["B/A exponent value"] == "" and r["B/A exponent error"] == ""


def test_only_a_new_state_is_a_new_row():
    rows, added = record([], doc(), "a")
    assert added and len(rows) == 1
    # The same state again (a refresh that changed nothing): no row.
    rows, added = record(rows, doc(v=0.3 + 1e-15), "b")
    assert not added and len(rows) == 1
    # More strain at one rate, the same exponents: a new state.
    rows, added = record(rows, doc(strain_low=120.0), "c")
    assert added and [r["label"] for r in rows] == ["a", "c"]
    # A second refresh on the same commit replaces its first.
    rows, added = record(rows, doc(v=0.31, strain_low=128.0), "c")
    assert added and [r["label"] for r in rows] == ["a", "c"] and float(rows[-1]["1/z value"]) == 0.31
    assert not same(rows[0], rows[1])


def test_the_table_is_newest_first_with_the_combined_error():
    rows, _ = record([], doc(), "old")
    rows, _ = record(rows, doc(v=0.25, strain_low=200.0), "new")
    lines = table(rows).splitlines()
    assert lines[2].startswith("| new | 0.001: 60, 0.0001: 200 | 0.250 (0.030) (0.040) | 0.05 |")
    assert lines[3].startswith("| old |")
    # No B/A: dashes, not a number.
    assert "| — | — |" in lines[2]
