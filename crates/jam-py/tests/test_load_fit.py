"""load_run and load_sweep against the files read with the csv and json
modules; fit and power_law on numpy arrays."""

import csv
import json
import shutil

import numpy as np
import pytest

import jam


def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [r[k] for r in rows] for k in rows[0]}


INTS = {"step", "rattlers", "pairs", "windows"}


def same_table(arrays, path):
    want = columns(path)
    assert list(arrays) == list(want)
    for k, cells in want.items():
        a = arrays[k]
        assert isinstance(a, np.ndarray) and a.shape == (len(cells),)
        if k in INTS:
            assert a.dtype == np.int64
            assert a.tolist() == [int(c) for c in cells]
        else:
            assert a.dtype == np.float64
            np.testing.assert_array_equal(a, np.array([float(c) for c in cells]))


def test_load_run_against_the_csv_module(tiny_run):
    out, summary, _ = tiny_run
    r = jam.load_run(out)
    assert r["dir"] == str(out)
    assert r["summary"] == json.loads((out / "summary.json").read_text()) == summary
    assert r["fit"] == json.loads((out / "fit.json").read_text())
    assert r["run"]["config"]["n"] == 64
    for key, name in [("timeseries", "timeseries.csv"), ("corr", "corr.csv"),
                      ("windows", "windows.csv"), ("observables", "observables.csv")]:
        same_table(r[key], out / name)
    assert np.isnan(r["corr"]["g"]).sum() == sum(1 for p in r["corr"]["pairs"] if p == 0)


def test_load_run_as_pandas(tiny_run):
    pd = pytest.importorskip("pandas")
    out, _, _ = tiny_run
    r = jam.load_run(out, as_pandas=True)
    assert isinstance(r["timeseries"], pd.DataFrame)
    np.testing.assert_array_equal(r["timeseries"]["p"].to_numpy(), jam.load_run(out)["timeseries"]["p"])


def test_load_sweep(tiny_run, tmp_path):
    out, summary, _ = tiny_run
    sweep = tmp_path / "sweep"
    run_dir = sweep / "phi-0.8433" / "rate-1e-2"  # jam_run::sweep::run_dir
    shutil.copytree(out, run_dir)
    (sweep / "sweep.json").write_text(json.dumps(
        {"runs": [{"phi": 0.8433, "rate": 0.01, "summary": summary}], "power_laws": []}))
    (sweep / "sweep.csv").write_text("phi,rate,model,xi,xi_err\n0.8433,0.01,exp1,2.5,\n")
    s = jam.load_sweep(sweep)
    assert s["sweep"]["runs"][0]["summary"] == summary
    assert s["table"]["model"] == ["exp1"]
    assert s["table"]["xi"].tolist() == [2.5] and np.isnan(s["table"]["xi_err"][0])
    (one,) = s["runs"]
    assert one["phi"] == 0.8433 and one["rate"] == 0.01 and one["dir"] == str(run_dir)
    same_table(one["timeseries"], run_dir / "timeseries.csv")


def test_load_refusals(tmp_path):
    with pytest.raises(FileNotFoundError):
        jam.load_run(tmp_path / "none")
    with pytest.raises(ValueError, match="holds no run"):
        jam.load_run(tmp_path)
    with pytest.raises(FileNotFoundError, match="no sweep.json"):
        jam.load_sweep(tmp_path)
    (tmp_path / "run.json").write_text("{}")
    (tmp_path / "timeseries.csv").write_text("step,strain\n1,0.5\n2\n")
    with pytest.raises(ValueError, match="line 3: expected 2 cells"):
        jam.load_run(tmp_path)


def test_fit_takes_numpy_arrays():
    L = 40.0
    x = np.arange(1, 81) * 0.25
    a, xi, b, ell = 1.0, 1.5, 0.4, 6.0
    f = lambda s: a * np.exp(-s / xi) - b * np.exp(-s / ell)
    g = f(x) + f(L - x)
    from_arrays = jam.fit(x, g, L)
    assert from_arrays["model"] == "exp2"
    assert from_arrays["params"]["xi"] == pytest.approx(xi, rel=1e-8)
    assert from_arrays["params"]["ell"] == pytest.approx(ell, rel=1e-8)
    from_lists = jam.fit(x.tolist(), g.tolist(), L)
    assert from_lists["params"] == from_arrays["params"]
    # float32 arrays and sigma as an array are converted.
    assert jam.fit(x, g, L, sigma=np.full_like(x, 1e-3))["model"] == "exp2"
    with pytest.raises(ValueError, match="one-dimensional"):
        jam.fit(np.ones((2, 2)), g, L)


def test_power_law_against_numpy():
    rng = np.random.default_rng(2)
    x = np.array([1e-2, 5e-3, 2e-3, 1e-3, 5e-4])
    y = 3.0 * x ** -0.4 * np.exp(rng.normal(0, 0.02, x.size))
    p = jam.power_law(x, y)
    slope, intercept = np.polyfit(np.log(x), np.log(y), 1)
    assert p["params"]["a"] == pytest.approx(slope, rel=1e-10)
    assert p["params"]["c"] == pytest.approx(np.exp(intercept), rel=1e-10)
    # Weighted: sigma(ln y) = sigma / y.
    s = 0.05 * y * np.linspace(1, 2, x.size)
    w = jam.power_law(x, y, s)
    slope_w, _ = np.polyfit(np.log(x), np.log(y), 1, w=y / s)
    assert w["params"]["a"] == pytest.approx(slope_w, rel=1e-10)
    with pytest.raises(ValueError, match="same length"):
        jam.power_law(x, y[:3])


def test_jackknife_error_of_a_mean_is_its_standard_error():
    # The leave-one-out means of n values have a jackknife error equal to
    # the standard error of their mean, std(ddof=1)/sqrt(n) (an identity
    # of the jackknife, independent of how the error is computed).
    rng = np.random.default_rng(5)
    v = rng.normal(3.0, 0.7, 12)
    loo = (v.sum() - v) / (v.size - 1)
    want = v.std(ddof=1) / np.sqrt(v.size)
    assert jam.jackknife_error(loo) == pytest.approx(want, rel=1e-12)
    assert jam.jackknife_error(loo.tolist()) == pytest.approx(want, rel=1e-12)
    # A nonlinear quantity: r_max-like steps, by the formula in numpy.
    est = np.array([4.5, 4.5, 5.5, 4.5, 3.5])
    n = est.size
    assert jam.jackknife_error(est) == pytest.approx(
        np.sqrt((n - 1) / n * np.sum((est - est.mean()) ** 2)), rel=1e-14)
    assert jam.jackknife_error([2.0, 2.0, 2.0]) == 0.0
    with pytest.raises(ValueError, match="2"):
        jam.jackknife_error([1.0])
    with pytest.raises(ValueError):
        jam.jackknife_error([1.0, float("nan")])
