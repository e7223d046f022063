"""Type stubs of jam, the Python module of the jam workspace (crates/jam-py).

Athermal shear-driven jamming of frictionless bidisperse disks in 2D: run a
sheared simulation (with observers written in Python), read frames, compute
statics and correlations, fit g(x) and power laws, load run and sweep
directories as numpy arrays. Units: small diameter d_s = 1, contact
stiffness k_e = 1, drag k_d = 1, time t0 = k_d d_s^2 / k_e (docs/python.md).
"""

import os
from typing import Any, Literal, Mapping, Optional, Protocol, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = Union[Sequence[float], npt.NDArray[Any]]

class State:
    """One configuration of a run, as an observer's measure(state) sees it.

    Arrays are in the run's memory order (id gives each disk's stable id).
    """

    @property
    def x(self) -> FloatArray:
        """Positions along the flow, wrapped into [0, L), d_s."""
    @property
    def y(self) -> FloatArray:
        """Positions across the flow, wrapped into [0, L), d_s."""
    @property
    def vx(self) -> FloatArray:
        """Nonaffine velocities dv_x = F_x / k_d, d_s/t0."""
    @property
    def vy(self) -> FloatArray:
        """Nonaffine velocities dv_y = F_y / k_d, d_s/t0."""
    @property
    def diameter(self) -> FloatArray:
        """Diameters, d_s."""
    @property
    def species(self) -> IntArray:
        """0 small, 1 big."""
    @property
    def id(self) -> IntArray:
        """Stable particle ids."""
    @property
    def strain(self) -> float:
        """Lees-Edwards strain gamma."""
    @property
    def step(self) -> int:
        """Step since the run's origin."""
    @property
    def time(self) -> float:
        """Time, t0."""
    @property
    def L(self) -> float:
        """Box side, d_s."""
    @property
    def shear_rate(self) -> float:
        """Shear rate gammadot, 1/t0."""

class Observer(Protocol):
    """What jam.run(observers=[...]) accepts: `name` (a CSV column), and
    `measure(state)` returning a float, or a dict of floats whose keys the
    optional attribute `columns` lists (columns `name.key`); optional
    `every` (strain between measurements, at least sample_every)."""

    @property
    def name(self) -> str: ...
    def measure(self, state: State, /) -> Union[float, Mapping[str, float]]: ...

class Frame(TypedDict):
    """One frame of jam.read_frames."""

    n: int
    L: float
    strain: float
    lees_edwards_offset: float
    shear_rate: float
    time: float
    step: int
    phi: float
    id: IntArray
    x: FloatArray
    y: FloatArray
    diameter: FloatArray
    species: IntArray
    type_id: IntArray
    vx: Optional[FloatArray]
    vy: Optional[FloatArray]

class FrameStatics(TypedDict):
    """The statics of one frame (jam.statics)."""

    frame: int
    strain: float
    step: int
    L: float
    E: float
    p: float
    P_xx: float
    P_yy: float
    P_xy: float
    pressure_tensor: list[list[float]]
    sigma: float
    z: float
    z_nr: float
    rattlers: int
    contacts: int

class LineCorrelations(TypedDict):
    """The columns of corr.csv, and the pooling behind them."""

    x: FloatArray
    g_x: FloatArray
    g_y: FloatArray
    g: FloatArray
    c_ne_se: FloatArray
    c_se_ne: FloatArray
    c_xx: FloatArray
    c_yy: FloatArray
    pairs: IntArray
    n: int
    h: float
    frames: int
    occupied: int
    mean_dv2: float

class WindowCorrelations(TypedDict):
    """The columns of windows.csv, and the pooling behind them."""

    r: FloatArray
    c_rot: FloatArray
    c_div: FloatArray
    c_rot_over_c_div: FloatArray
    windows: IntArray
    dr: float
    frames: int
    particles: int
    mean_dv2: float

class Correlations(TypedDict):
    """What jam.correlations returns."""

    frames: int
    L: float
    corr: Optional[LineCorrelations]
    windows: Optional[WindowCorrelations]

def run(
    out: PathLike,
    *,
    threads: Optional[int] = None,
    observers: Optional[Sequence[Observer]] = None,
    n: int = ...,
    phi: float = ...,
    ratio: float = ...,
    rate: float = ...,
    dt: float = ...,
    integrator: Literal["heun", "euler"] = ...,
    seed: int = ...,
    transient: float = ...,
    strain: float = ...,
    sample_every: float = ...,
    corr_every: float = ...,
    window_every: Optional[float] = ...,
    frames_every: float = ...,
    checkpoint_every: float = ...,
    grid_h: float = ...,
    centres: int = ...,
    skin: float = ...,
    from_: Optional[PathLike] = ...,
) -> dict[str, Any]:
    """Run (or continue) a sheared simulation in the directory `out`, as
    `jam run --out OUT`, and return the dict summary.json holds. Settings
    default to jam.defaults(); observers are sampled with the statics into
    observables.csv. Raises ValueError for bad settings or observers,
    RuntimeError when the run fails (an observer's exception is its
    __cause__), KeyboardInterrupt on Ctrl-C (after a checkpoint)."""

def defaults() -> dict[str, Any]:
    """The default settings of jam.run (the key `from` is passed as `from_`)."""

def box_length(n: int, phi: float, ratio: float = 1.4) -> float:
    """Box side L of n bidisperse disks at packing fraction phi, as jam run builds it."""

def steps_for_interval(interval: float, rate: float, dt: float) -> int:
    """The steps jam run takes for a strain interval: interval / (|rate| dt)
    as a whole count (nearest within 1e-9, else rounded up; 0 for interval <= 0)."""

def strain_per_step(rate: float, dt: float) -> float:
    """The strain of one step, |rate| dt (dt at zero rate)."""

def read_frames(path: PathLike) -> list[Frame]:
    """Every frame of an extended-XYZ file or LAMMPS dump, arrays as numpy arrays."""

def statics(path: PathLike) -> list[FrameStatics]:
    """The statics of every frame of a file, as `jam analyze FILE --json`."""

def correlations(
    frames: Union[PathLike, Mapping[str, Any], Sequence[Mapping[str, Any]]],
    *,
    grid_h: float = 0.5,
    centres: int = 16,
    line: bool = True,
    windows: bool = True,
) -> Correlations:
    """g_x, g_y, g(x) and C_rot, C_div of the nonaffine velocities of frames
    (a path, a frame dict or a list of them), pooled, as a run computes them."""

def fit(
    x: ArrayLike, g: ArrayLike, L: float, sigma: Optional[ArrayLike] = None
) -> dict[str, Any]:
    """The fit protocol of jam run (exp2, else exp1) on g(x); the chosen
    model's report, with the whole protocol under "outcome"."""

def power_law(x: ArrayLike, y: ArrayLike, sigma: Optional[ArrayLike] = None) -> dict[str, Any]:
    """y = c x^a by weighted least squares in log-log (jam fit --model power)."""

def jackknife_error(estimates: ArrayLike) -> float:
    """Jackknife standard error from leave-one-block-out estimates,
    sqrt((n-1)/n sum (theta_i - mean)^2), as jam run's fit errors."""

class JackknifeTable(TypedDict):
    """One table of jam.jackknife_tables."""

    corr: Optional[LineCorrelations]
    windows: Optional[WindowCorrelations]

class JackknifeTables(TypedDict):
    """What jam.jackknife_tables returns."""

    blocks: int
    pooled: JackknifeTable
    leave_one_out: list[JackknifeTable]

def jackknife_tables(path: PathLike) -> JackknifeTables:
    """The pooled and leave-one-block-out corr/windows tables of a run's
    jackknife blocks (checkpoint.json, or blocks.json with its line_blocks
    and window_blocks, or a run or pool directory: its complete blocks, or
    its blocks-*.json pooled in name order)."""

def load_run(dir: PathLike, *, as_pandas: bool = False) -> dict[str, Any]:
    """A run directory: run, summary, fit (dicts from JSON) and timeseries,
    corr, windows, observables (dicts of numpy arrays, or pandas DataFrames)."""

def load_sweep(dir: PathLike, *, as_pandas: bool = False) -> dict[str, Any]:
    """A sweep directory: sweep (sweep.json), table (sweep.csv's columns),
    runs (load_run of each run, with phi and rate)."""
