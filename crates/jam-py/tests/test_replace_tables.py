"""docs/replace_tables.py (docs/refresh_pools.sh's): a table goes where the
page holds its header, once; a header held twice is refused; one not held
is left out. Checked against pages written out by hand."""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "docs"))
from replace_tables import replace  # noqa: E402

PAGE = """# A page

Some prose | with a bar.

| a | b |
|---|---|
| 1 | 2 |
| 3 | 4 |

Between.

| c | d |
|---|---|
| 5 | 6 |
""".split("\n")


def test_a_table_replaces_the_one_with_its_header_only():
    new = ["| c | d |", "|---|---|", "| 7 | 8 |", "| 9 | 10 |", "", "| z | y |", "|---|---|", "| 0 | 0 |"]
    page, n = replace(PAGE, new)
    assert n == 1
    # The prose and the other table as they were; the table "| z | y |"
    # left out.
    assert page == PAGE[:11] + ["| c | d |", "|---|---|", "| 7 | 8 |", "| 9 | 10 |", ""]


def test_a_header_the_page_holds_twice_is_refused():
    twice = PAGE + ["| a | b |", "|---|---|", "| 0 | 0 |"]
    with pytest.raises(SystemExit, match="2 times"):
        replace(twice, ["| a | b |", "|---|---|", "| 9 | 9 |"])


def test_two_tables_with_no_blank_line_between_are_two():
    """A script that prints its tables without a blank line between them:
    the second header is not a row of the first."""
    new = ["| a | b |", "|---|---|", "| 7 | 8 |", "| c | d |", "|---|---|", "| 9 | 10 |"]
    page, n = replace(PAGE, new)
    assert n == 2
    assert page == PAGE[:4] + ["| a | b |", "|---|---|", "| 7 | 8 |"] + PAGE[8:11] + \
        ["| c | d |", "|---|---|", "| 9 | 10 |", ""]
