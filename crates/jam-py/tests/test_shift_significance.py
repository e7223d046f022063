"""docs/shift_significance.py's jackknife of an exponent's start systematic
against an independent reference: for small changes the exponent is linear
in the logs of the values, slope = sum_i c_i ln y_i with the weighted
least-squares coefficients c_i, so the variance of its change is
sum_i c_i^2 var(change of ln y_i), each rate's variance its own jackknife's."""
import math
import pathlib
import random
import sys

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
sys.path.insert(0, str(DOCS))
from shift_significance import exponent_change, jackknife_variance  # noqa: E402


def coefficients(x, errs, y):
    """The weighted least-squares slope of ln y against ln x as sum_i c_i ln y_i
    (weights (y / sigma)^2: sigma(ln y) = sigma / y)."""
    u = [math.log(v) for v in x]
    w = [(yi / e) ** 2 for yi, e in zip(y, errs)]
    mean = sum(wi * ui for wi, ui in zip(w, u)) / sum(w)
    norm = sum(wi * (ui - mean) ** 2 for wi, ui in zip(w, u))
    return [wi * (ui - mean) / norm for wi, ui in zip(w, u)]


def linear_error(x, errs, central, shifted, tables):
    """The first-order error of the exponent change: the central and the
    shifted fit weigh the rates differently (their values differ), so a
    table's noise shared by both fits enters with the difference of the
    coefficients."""
    c_c, c_s = coefficients(x, errs, central), coefficients(x, errs, shifted)
    var = 0.0
    for a, b, pairs in zip(c_c, c_s, tables):
        v = [b * math.log(s) - a * math.log(c) for c, s in pairs]
        mean = sum(v) / len(v)
        var += (len(v) - 1) / len(v) * sum((q - mean) ** 2 for q in v)
    return math.sqrt(var)


def synthetic(seed):
    rng = random.Random(seed)
    x = [1e-3, 5e-4, 2e-4, 1e-4, 5e-5]
    central = [2.0 * r ** -0.3 for r in x]
    errs = [0.04 * c for c in central]
    shifted = [c * (1.0 + 0.03 * i) for i, c in enumerate(central)]
    tables = []
    for i, (c, s) in enumerate(zip(central, shifted)):
        # Leave-one-out tables: small shared noise plus a change of their own
        # that grows with i (a later start sees less of the short term).
        pairs = []
        for _ in range(30 + 10 * i):
            shared = rng.gauss(0.0, 2e-3)
            own = rng.gauss(0.0, 5e-4 * (1 + i))
            pairs.append((c * (1 + shared), s * (1 + shared + own)))
        tables.append(pairs)
    return x, errs, central, shifted, tables


def test_exponent_change_error_is_the_linear_propagation():
    for seed in range(3):
        x, errs, central, shifted, tables = synthetic(seed)
        change, error = exponent_change(x, errs, central, shifted, tables)
        # A change that grows along the rates tilts the line: it is negative
        # in ln(rate) (the values rise as the rate falls).
        assert change < 0 and abs(change) > 5 * error, (change, error)
        ref = linear_error(x, errs, central, shifted, tables)
        assert abs(error / ref - 1) < 0.01, (error, ref)


def test_a_rate_without_every_table_gives_no_error():
    x, errs, central, shifted, tables = synthetic(7)
    tables[2][5] = (tables[2][5][0], None)
    change, error = exponent_change(x, errs, central, shifted, tables)
    assert error is None and math.isfinite(change)


def test_jackknife_variance_of_leave_one_out_means_is_the_variance_of_the_mean():
    rng = random.Random(3)
    data = [rng.gauss(1.0, 0.5) for _ in range(40)]
    n = len(data)
    loo = [(sum(data) - d) / (n - 1) for d in data]
    mean = sum(data) / n
    var_of_mean = sum((d - mean) ** 2 for d in data) / (n - 1) / n
    assert abs(jackknife_variance(loo) / var_of_mean - 1) < 1e-12
