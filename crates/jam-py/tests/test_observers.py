"""Observers written in Python: their series in observables.csv and the
summary, against the same quantity computed from the run's frames."""

import csv
import json

import numpy as np
import pytest

import jam
from conftest import RUN


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_series_matches_the_frames(tiny_run):
    out, summary, obs = tiny_run
    table = rows(out / "observables.csv")
    samples = rows(out / "timeseries.csv")
    assert [r["step"] for r in table] == [r["step"] for r in samples]
    assert obs.calls == len(table) == summary["samples"]
    # frames.xyz holds v = u(y) + dv at the same steps: dv from the frames.
    by_step = {f["step"]: f for f in jam.read_frames(out / "frames.xyz")}
    matched = 0
    for r in table:
        f = by_step.get(int(r["step"]))
        if f is None:
            continue
        u = f["shear_rate"] * (f["y"] - f["L"] / 2)
        dv2 = np.mean((f["vx"] - u) ** 2 + f["vy"] ** 2)
        assert float(r["dv2"]) == pytest.approx(dv2, rel=1e-9)
        matched += 1
    assert matched >= 15
    # The summary's blocking mean is the mean of the column.
    values = np.array([float(r["dv2"]) for r in table])
    assert summary["observables"]["dv2"]["mean"] == pytest.approx(values.mean(), rel=1e-12)
    assert json.loads((out / "summary.json").read_text())["observables"].keys() == {"dv2"}


class Columns:
    """A dict of floats, measured every 0.05 of strain."""

    name = "box"
    columns = ["strain", "n"]
    every = 0.05

    def __init__(self) -> None:
        self.strains = []

    def measure(self, state):
        assert state.x.shape == state.vx.shape == state.diameter.shape == (64,)
        assert state.L == pytest.approx(jam.box_length(64, 0.8433))
        self.strains.append(state.strain)
        return {"strain": state.strain, "n": float(len(state.x))}


def test_dict_observer_with_every(tmp_path):
    obs = Columns()
    s = jam.run(tmp_path / "r", threads=1, observers=[obs], **RUN)
    table = rows(tmp_path / "r" / "observables.csv")
    assert list(table[0].keys()) == ["step", "strain", "box.strain", "box.n"]
    assert set(s["observables"]) == {"box.strain", "box.n"}
    # Measured at the first sample at or after each multiple of 0.05; the
    # rows between repeat the last value.
    assert np.allclose(obs.strains, [0.11, 0.15, 0.2, 0.25, 0.3])  # samples from 0.11
    for r in table:
        held = max(m for m in obs.strains if m <= float(r["strain"]) + 1e-9)
        assert float(r["box.strain"]) == pytest.approx(held)
        assert float(r["box.n"]) == 64


class Failing:
    name = "failing"

    def measure(self, state):
        if state.strain > 0.205:
            raise ZeroDivisionError("measured too far")
        return state.strain


class Constant:
    name = "failing"

    def measure(self, state):
        return 1.0


def test_an_exception_stops_the_run_and_keeps_what_was_written(tmp_path):
    out = tmp_path / "r"
    with pytest.raises(RuntimeError, match="failing raised ZeroDivisionError: measured too far") as e:
        jam.run(out, threads=1, observers=[Failing()], **RUN)
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    written = rows(out / "observables.csv")
    assert [round(float(r["strain"]), 6) for r in written][-1] == 0.2
    assert all(float(r["failing"]) == pytest.approx(float(r["strain"])) for r in written)
    # The statics' row of the failed sample was written before the observer ran.
    assert len(rows(out / "timeseries.csv")) == len(written) + 1
    assert (out / "checkpoint.json").exists() and not (out / "summary.json").exists()
    # The same call continues from the last checkpoint (strain 0.2).
    s = jam.run(out, threads=1, observers=[Constant()], **RUN)
    assert s["samples"] == 20  # strain 0.11 to 0.3
    after = rows(out / "observables.csv")
    assert [r["failing"] for r in after[:len(written) - 1]] == [r["failing"] for r in written[:-1]]


def test_bad_observers_are_refused(tmp_path):
    class NoName:
        def measure(self, state):
            return 0.0

    class Slow:
        name = "slow"
        every = 0.001

        def measure(self, state):
            return 0.0

    class NotANumber:
        name = "text"

        def measure(self, state):
            return "high"

    with pytest.raises(TypeError, match="no attribute `name`"):
        jam.run(tmp_path / "a", observers=[NoName()], **RUN)
    with pytest.raises(ValueError, match="every .* must be at least sample_every"):
        jam.run(tmp_path / "b", observers=[Slow()], **RUN)
    with pytest.raises(ValueError, match="two observer columns are named failing"):
        jam.run(tmp_path / "c", observers=[Constant(), Constant()], **{**RUN, "strain": 0.2})
    with pytest.raises(RuntimeError, match="must return a float, got str") as e:
        jam.run(tmp_path / "d", observers=[NotANumber()], **RUN)
    assert isinstance(e.value.__cause__, TypeError)
