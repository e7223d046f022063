#!/usr/bin/env python3
"""Put a script's markdown tables into a page, in place (docs/refresh_pools.sh):

    python3 docs/replace_tables.py PAGE TABLES

Every table of TABLES (a header line `| ... |`, a `|---` line, rows) replaces
the page's table with the same header line; a header the page holds more
than once is an error, so nothing is put in the wrong place, and one it
does not hold is named and left out. Prints how many tables it replaced.
"""
import sys


def tables(lines):
    """(start, end) of every markdown table in `lines`."""
    found, i = [], 0
    while i < len(lines):
        if lines[i].startswith("| ") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            j = i + 2
            # A row followed by a rule is the header of the next table
            # (two tables with no blank line between them).
            while j < len(lines) and lines[j].startswith("| ") and not (
                    j + 1 < len(lines) and lines[j + 1].startswith("|---")):
                j += 1
            found.append((i, j))
            i = j
        else:
            i += 1
    return found


def replace(page, new):
    """`page` (lines) with the tables of `new` (lines) put in; the number replaced."""
    page, done = list(page), 0
    for i, j in reversed(tables(new)):
        header = new[i]
        at = [(a, b) for a, b in tables(page) if page[a] == header]
        if len(at) > 1:
            raise SystemExit(f"the page holds the table {header!r} {len(at)} times, not once")
        if not at:
            print(f"not on the page, left out: {header}", file=sys.stderr)
            continue
        a, b = at[0]
        page[a:b] = new[i:j]
        done += 1
    return page, done


def main(argv):
    if len(argv) != 3:
        raise SystemExit(__doc__)
    page = open(argv[1]).read().split("\n")
    new = open(argv[2]).read().split("\n")
    page, n = replace(page, new)
    open(argv[1], "w").write("\n".join(page))
    print(f"{argv[1]}: replaced {n} tables")


if __name__ == "__main__":
    main(sys.argv)
