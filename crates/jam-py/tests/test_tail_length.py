"""docs/tail_length.py's one-term tail fit against analytic g(x): two
exponentials with the periodic image, whose tail length it must return
from a start where the short term has died out, and a flat g with no
decay length in range."""
import math
import pathlib
import sys

import numpy as np
import pytest

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
sys.path.insert(0, str(DOCS))
from tail_length import tail_fit  # noqa: E402

L = 300.0
X = np.arange(0.0, L, 0.5)


def image(x, length):
    return np.exp(-x / length) + np.exp(-(L - x) / length)


@pytest.mark.parametrize("ell", [6.0, 15.0, 40.0])
def test_the_tail_length_of_two_exponentials(ell):
    # xi = 2: from x_t = 60 the short term is exp(-30) of its amplitude,
    # under 1e-6 of the tail's there even at ell = 6.
    g = 0.9 * image(X, 2.0) - 0.004 * image(X, ell)
    got, b = tail_fit(X, g, L, 60.0)
    assert got == pytest.approx(ell, rel=1e-4)
    assert b == pytest.approx(0.004, rel=1e-3)


def test_a_start_inside_the_short_term_biases_it():
    # The same g from x_t = 4, where the short term dominates: the one-term
    # fit cannot return the tail's length (the reason the script starts
    # past g's minimum).
    g = 0.9 * image(X, 3.0) - 0.004 * image(X, 15.0)
    got, _ = tail_fit(X, g, L, 4.0)
    assert got is None or abs(got - 15.0) > 1.0


def test_no_decay_in_range_is_none():
    # A constant offset: the best length is at the grid's long edge.
    got, _ = tail_fit(X, np.full_like(X, -1e-3), L, 30.0)
    assert got is None


def test_too_few_points_is_an_error():
    with pytest.raises(ValueError, match="fewer than 3 points"):
        tail_fit(X, -image(X, 10.0), L, L / 2 - 0.6)


def test_the_exponent_table_fits_a_power_law_in_the_rate():
    # ell_t = 2 rate^-0.4 exactly (errors 5 %): the tail row must give
    # 0.400 with chi^2 0; exp2's ell = 3 rate^-0.3 gives 0.300.
    from tail_length import exponent_table
    rates = [1e-3, 5e-4, 2e-4, 1e-4]
    first = [(g, 2.0 * g ** -0.4, 0.1 * g ** -0.4) for g in rates]
    pts = [{"rate": g, "n": 65536, "model": "exp2", "ell": 3.0 * g ** -0.3, "ell_error": 0.15 * g ** -0.3,
            "_shifted": {"ell": []}} for g in rates]
    rows = exponent_table(first, pts).splitlines()
    assert rows[2].startswith("| tail from x_min + 0.5 ell | 0.001, 0.0005, 0.0002, 0.0001 | 0.400 (")
    assert rows[2].endswith("| 0.00 |")
    assert "| 0.300 (" in rows[3]
