"""docs/reproduction.json is what docs/reproduction_json.py makes from the
committed tables under docs/data/chain-65536 (issue 18: every number in it
from a committed script): a table added or refitted without regenerating
the JSON, or a number edited by hand, fails here."""
import json
import math
import re
import pathlib
import subprocess
import sys

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
sys.path.insert(0, str(DOCS))
from pool_growth import pool_dirs  # noqa: E402


def test_reproduction_json_is_the_scripts_output():
    out = subprocess.run([sys.executable, str(DOCS / "reproduction_json.py")],
                         capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == json.loads((DOCS / "reproduction.json").read_text()), (
        "docs/reproduction.json is stale: python3 docs/reproduction_json.py > docs/reproduction.json")


def test_block_trend_tables_are_quoted_in_reproduction_md():
    """docs/block_trend.py on every committed pool prints the two
    C_rot/C_div tables reproduction.md quotes ("C_rot/C_div at large r, with
    errors"): a pool regenerated without updating the page fails here."""
    files = pool_dirs(str(DOCS / "data" / "chain-65536"))
    out = subprocess.run([sys.executable, str(DOCS / "block_trend.py"), *files],
                         capture_output=True, text=True, check=True).stdout
    rows = [line for line in out.splitlines()
            if line.startswith("| rate-")]
    assert len(rows) >= len(files), out
    page = (DOCS / "reproduction.md").read_text()
    missing = [r for r in rows if r not in page]
    assert not missing, "reproduction.md does not quote block_trend.py's rows:\n" + "\n".join(missing)


def test_status_tables_are_quoted_in_reproduction_md():
    """docs/status_tables.py (the page's lead, from reproduction.json) prints
    rows the page quotes: a refreshed JSON without the page updated fails."""
    out = subprocess.run([sys.executable, str(DOCS / "status_tables.py")],
                         capture_output=True, text=True, check=True).stdout
    rows = [line for line in out.splitlines()
            if line.startswith("| ") and not line.startswith(("| rate |", "| exponent |"))]
    assert len(rows) >= 6, out
    page = (DOCS / "reproduction.md").read_text()
    missing = [r for r in rows if r not in page]
    assert not missing, "reproduction.md does not quote status_tables.py's rows:\n" + "\n".join(missing)


def test_tail_length_table_is_quoted_in_reproduction_md():
    """docs/tail_length.py on the committed pools prints the rows the page
    quotes ("The tail alone gives the same length"): a pool regenerated
    without the page updated fails here."""
    out = subprocess.run([sys.executable, str(DOCS / "tail_length.py")],
                         capture_output=True, text=True, check=True).stdout
    rows = [line for line in out.splitlines() if line.startswith("| 0") or line.startswith("| 5e")
            or line.startswith("| tail from") or line.startswith("| exp2 (")]
    assert len(rows) >= 7, out  # six rates and the two exponent rows at least
    page = (DOCS / "reproduction.md").read_text()
    missing = [r for r in rows if r not in page]
    assert not missing, "reproduction.md does not quote tail_length.py's rows:\n" + "\n".join(missing)


def test_exponent_history_is_recorded_and_quoted_in_reproduction_md():
    """docs/data/exponent-history.csv ends with the committed JSON's state
    (docs/refresh_pools.sh records every refresh), and the page quotes the
    rows docs/exponent_history.py prints from it ("First exponents")."""
    from exponent_history import read, same, state
    doc = json.loads((DOCS / "reproduction.json").read_text())
    assert same(read()[-1], state(doc, "now")), \
        "the JSON's exponents are not the history's last row: run docs/refresh_pools.sh"
    out = subprocess.run([sys.executable, str(DOCS / "exponent_history.py")],
                         capture_output=True, text=True, check=True).stdout
    rows = [line for line in out.splitlines() if line.startswith("| ") and not line.startswith("| quantity")
            and not line.startswith("| recorded")]
    assert len(rows) >= 10, out
    page = (DOCS / "reproduction.md").read_text()
    missing = [r for r in rows if r not in page]
    assert not missing, "reproduction.md does not quote exponent_history.py's rows:\n" + "\n".join(missing)


def quoted(text, value):
    """`value (e) (s)` as quoted, in units of its last digit, matches the JSON to rounding."""
    v, e, s = value
    m = re.fullmatch(r"(-?\d+\.(\d+)) \((\d+)\) \((\d+)\)", text)
    assert m, text
    unit = 10.0 ** -len(m.group(2))
    for quoted_value, true in ((float(m.group(1)), v), (int(m.group(3)) * unit, e), (int(m.group(4)) * unit, s)):
        assert abs(quoted_value - true) <= 0.5 * unit + 1e-12, f"{text} is not {v} ({e}) ({s})"


def test_the_prose_quotes_the_current_exponents():
    """The bold exponent statements of "First exponents" are the JSON's
    values: prose written at an earlier state of the pools fails here (the
    trap that made the history a generated table)."""
    doc = json.loads((DOCS / "reproduction.json").read_text())
    q = {x["name"]: (x["value"], x["error"], x["systematic"]) for x in doc["quantities"]}
    page = " ".join((DOCS / "reproduction.md").read_text().split())
    for name, pattern in (("1/z", r"\*\*1/z = ([^*]+)\*\*"), ("1/z'", r"\*\*1/z' = ([^*]+)\*\*"),
                          ("B/A exponent", r"\*\*The B/A exponent, ([^*]+)\*\*")):
        found = re.findall(pattern, page)
        assert len(found) == 1, (name, found)
        quoted(found[0], q[name])


def test_the_lead_counts_the_rates_at_15_percent():
    """The lead's "ell is at 15 % at K rates of M" counts the chain's exp2
    rates whose ell meets the issue's 15 % (statistical and start
    systematic in quadrature), from the JSON."""
    from reproduction_json import chain_rows
    from status_tables import ELL_TARGET
    doc = json.loads((DOCS / "reproduction.json").read_text())
    rates = [r for r in chain_rows(doc["rates"]) if r["model"] == "exp2" and r["ell"]]
    met = [r for r in rates if math.hypot(r["ell_error"], r["ell_systematic"] or 0.0) / r["ell"] <= ELL_TARGET]
    words = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"]
    page = " ".join((DOCS / "reproduction.md").read_text().split())
    found = re.findall(r"\*\*ell is at 15 % at (\w+) rates? of (\w+)\*\*", page)
    assert found == [(words[len(met)], words[len(rates)])], (found, len(met), len(rates))


def test_the_frame_strain_is_the_interval_in_whole_steps():
    """pool_growth.frame_strain takes corr_every in whole steps as the run
    does (jam_integrate::whole_steps): exact at 1e-3 (50 steps), rounded
    up at 3e-4 (166.67 steps, taken as 167)."""
    from pool_growth import frame_strain
    assert abs(frame_strain({"rate": 1e-3, "dt": 0.2, "corr_every": 0.01}) - 0.01) < 1e-15
    assert abs(frame_strain({"rate": 3e-4, "dt": 0.2, "corr_every": 0.01}) - 167 * 6e-5) < 1e-15
    assert abs(frame_strain({"rate": 0.0, "dt": 0.2, "corr_every": 0.5}) - 0.6) < 1e-15
