"""Shared fixtures of the pytest tests of the jam package (run them with
crates/jam-py/run_pytest.sh, which installs the package in a venv)."""

import numpy as np
import pytest

import jam

# A tiny run: N = 64 at rate 1e-2, samples and frames every 0.01 of strain.
RUN = dict(n=64, rate=1e-2, strain=0.3, transient=0.1, sample_every=0.01,
           corr_every=0.02, window_every=0.02, frames_every=0.01,
           checkpoint_every=0.1, centres=4, seed=3)


class MeanSquareNonaffine:
    """<|dv|^2> over the disks, and its x part as a second observer."""

    name = "dv2"

    def __init__(self) -> None:
        self.calls = 0

    def measure(self, state: "jam.State") -> float:
        self.calls += 1
        return float(np.mean(state.vx ** 2 + state.vy ** 2))


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """(directory, summary, observer) of a finished tiny run with frames."""
    out = tmp_path_factory.mktemp("run") / "tiny"
    obs = MeanSquareNonaffine()
    summary = jam.run(out, threads=1, observers=[obs], **RUN)
    return out, summary, obs
