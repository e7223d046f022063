"""jam.jackknife_tables against sums taken in numpy from checkpoint.json's
own blocks (an independent reference for the leave-one-out arithmetic),
and against the run's corr.csv for the pooled table."""

import json
import pathlib
import sys

import numpy as np
import pytest

import jam

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "docs"))
from pool_growth import pool_dirs, pool_files  # noqa: E402


def test_leave_one_out_tables_are_the_sums_without_one_block(tiny_run):
    out, _, _ = tiny_run
    ck = json.loads((out / "checkpoint.json").read_text())
    t = jam.jackknife_tables(out / "checkpoint.json")
    lines, wins = ck["line_blocks"], ck["window_blocks"]
    assert t["blocks"] == len(lines) == len(wins) >= 2
    assert len(t["leave_one_out"]) == t["blocks"]
    # The pooled table is the run's corr.csv (written from the run's own
    # pooled accumulator, not from its blocks).
    corr = jam.load_run(out)["corr"]
    np.testing.assert_allclose(t["pooled"]["corr"]["g"], corr["g"], rtol=1e-12, equal_nan=True)
    assert t["pooled"]["corr"]["pairs"].tolist() == corr["pairs"].tolist()
    s_yy = np.array([b["s_yy"] for b in lines])
    pairs = np.array([b["pairs"] for b in lines], dtype=float)
    for k, loo in enumerate(t["leave_one_out"]):
        keep = np.arange(len(lines)) != k
        m = pairs[keep].sum(0)
        # no pair at a distance: NaN (the FFT sums there are round-off, not 0)
        c_yy = np.where(m > 0, s_yy[keep].sum(0) / np.where(m > 0, m, 1.0), np.nan)
        g_y = c_yy / c_yy[0]
        np.testing.assert_allclose(loo["corr"]["g_y"], g_y, rtol=1e-10, equal_nan=True)
        assert loo["corr"]["frames"] == sum(b["frames"] for i, b in enumerate(lines) if i != k)
        w = loo["windows"]
        assert w["frames"] == sum(b["frames"] for i, b in enumerate(wins) if i != k)
        assert w["windows"].tolist() == np.sum(
            [b["windows"] for i, b in enumerate(wins) if i != k], axis=0).tolist()
    # A jackknife error of the pooled g at one distance from those tables.
    e = jam.jackknife_error([loo["corr"]["g"][3] for loo in t["leave_one_out"]])
    assert e > 0


def test_bad_block_files_are_refused(tmp_path):
    p = tmp_path / "b.json"
    p.write_text("{}")
    with pytest.raises(ValueError, match="no line_blocks or window_blocks"):
        jam.jackknife_tables(p)
    p.write_text("not json")
    with pytest.raises(ValueError, match="not JSON"):
        jam.jackknife_tables(p)
    p.write_text('{"line_blocks": [{"frames": "x"}]}')
    with pytest.raises(ValueError, match="line_blocks"):
        jam.jackknife_tables(p)
    with pytest.raises(OSError):
        jam.jackknife_tables(tmp_path / "missing.json")


def test_a_directory_is_read_as_jam_run_reads_it(tiny_run, tmp_path):
    """A run directory gives its checkpoint's blocks (a finished run: all of
    them); a directory without blocks is refused. (The pooling of a pool
    directory's files, in name order, is tested in crates/jam-run's
    blocks.rs; the committed pools below against their tables.)"""
    out, _, _ = tiny_run
    by_file = jam.jackknife_tables(out / "checkpoint.json")
    by_dir = jam.jackknife_tables(out)
    assert by_dir["blocks"] == by_file["blocks"]
    np.testing.assert_array_equal(by_dir["pooled"]["corr"]["g"], by_file["pooled"]["corr"]["g"])
    for loo_dir, loo_file in zip(by_dir["leave_one_out"], by_file["leave_one_out"]):
        np.testing.assert_array_equal(loo_dir["windows"]["c_rot"], loo_file["windows"]["c_rot"])
    with pytest.raises(ValueError, match="no checkpoint.json, blocks.json or blocks-"):
        jam.jackknife_tables(tmp_path)


def committed_pools():
    """The pool directories under docs/data/chain-65536 (docs/pool_runs.sh)."""
    data = pathlib.Path(__file__).resolve().parents[3] / "docs" / "data" / "chain-65536"
    pools = [pathlib.Path(d) for d in pool_dirs(str(data))]
    assert pools, f"no pool under {data}"
    return pools


def test_committed_blocks_files_give_their_tables():
    """jam_run::blocks files (docs/pool_runs.sh) read in Python: the pooled
    tables of a pool directory are the committed corr.csv and windows.csv
    in it, over all its files' blocks."""
    for d in committed_pools():
        t = jam.jackknife_tables(d)
        files = pool_files(str(d))
        assert t["blocks"] == sum(len(json.load(open(f))["line_blocks"]) for f in files)
        corr = np.genfromtxt(d / "corr.csv", delimiter=",", names=True)
        windows = np.genfromtxt(d / "windows.csv", delimiter=",", names=True)
        np.testing.assert_allclose(t["pooled"]["corr"]["g"], corr["g"], rtol=1e-12,
                                   equal_nan=True)
        np.testing.assert_allclose(t["pooled"]["windows"]["c_rot"], windows["c_rot"],
                                   rtol=1e-12, equal_nan=True)
