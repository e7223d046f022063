"""A small user of jam, checked against the stubs (jam.pyi) with
`mypy --strict` by test_stubs.py; not run."""

from pathlib import Path

import numpy as np
import numpy.typing as npt

import jam


class MeanSpeed:
    name = "mean_speed"
    every = 0.05

    def measure(self, state: jam.State) -> float:
        return float(np.mean(np.hypot(state.vx, state.vy)))


def analyse(out: Path) -> float:
    summary = jam.run(out, n=256, rate=1e-2, strain=1.0, transient=0.5,
                      frames_every=0.1, observers=[MeanSpeed()])
    frames = jam.read_frames(out / "frames.xyz")
    x: npt.NDArray[np.float64] = frames[0]["x"]
    st = jam.statics(out / "checkpoint.xyz")[0]
    c = jam.correlations(frames, grid_h=0.5, centres=8)
    line = c["corr"]
    assert line is not None
    fit = jam.fit(line["x"][1:], line["g"][1:], c["L"])
    loaded = jam.load_run(out)
    law = jam.power_law([1.0, 2.0, 4.0], [1.0, 0.5, 0.25])
    spread: float = jam.jackknife_error(np.array([1.0, 1.1, 0.9]))
    length: float = jam.box_length(256, 0.8433)
    settings = jam.defaults()
    return (float(summary["p"]["mean"]) + st["z"] + float(fit["params"]["xi"]) + float(x[0])
            + len(loaded) + float(law["params"]["a"]) + length + len(settings) + spread)
