"""Checks of the Python module `jam`, run by tests/python_import.rs.

Usage: python3 check_module.py MODULE_DIR WORK_DIR
MODULE_DIR holds the built module (jam.abi3.so); WORK_DIR is an empty
directory for the runs. Exits non-zero (an AssertionError) on any failure.

numpy is optional here: without it the functions that return arrays
(read_frames, correlations, load_run, observers) must raise ImportError
naming numpy, and the rest (run, statics, fit on lists, refusals, the GIL,
Ctrl-C) is checked all the same; with it read_frames is checked too. The
numpy-facing API is tested in depth by the pytest tests (run_pytest.sh).
"""

import _thread
import csv
import json
import math
import os
import pathlib
import sys
import signal
import threading
import time

module_dir, work = sys.argv[1], pathlib.Path(sys.argv[2])
sys.path.insert(0, module_dir)

import jam  # noqa: E402

try:
    import numpy  # noqa: F401
    HAVE_NUMPY = True
except ImportError:
    HAVE_NUMPY = False

assert pathlib.Path(jam.__file__).parent == pathlib.Path(module_dir), jam.__file__
assert jam.__version__, "no __version__"
for f in (jam.run, jam.read_frames, jam.statics, jam.fit, jam.defaults, jam.correlations,
          jam.power_law, jam.load_run, jam.load_sweep, jam.box_length, jam.jackknife_error,
          jam.jackknife_tables, jam.steps_for_interval, jam.strain_per_step):
    assert f.__doc__ and len(f.__doc__) > 100, f"{f.__name__} has no docstring"
# jackknife_error on a list (no numpy needed): estimates 1, 2, 3 give
# sqrt(2/3 * 2).
assert abs(jam.jackknife_error([1.0, 2.0, 3.0]) - (4.0 / 3.0) ** 0.5) < 1e-15

# --- run: N = 64 to strain 0.2 at rate 1e-2 (100 Heun steps at dt = 0.2),
# with another Python thread counting while it steps (the GIL is released).
out = work / "run"
counting = True
count = 0


def counter():
    global count
    while counting:
        count += 1


thread = threading.Thread(target=counter)
thread.start()
before = count
summary = jam.run(str(out), n=64, strain=0.2, rate=1e-2, transient=0.1, seed=3)
during = count - before
counting = False
thread.join()
with open(out / "summary.json") as f:
    on_disk = json.load(f)
assert summary == on_disk, "jam.run's dict differs from summary.json"
assert type(summary["n"]) is int and summary["n"] == 64, summary["n"]
assert summary["rate"] == 1e-2 and summary["phi"] == 0.8433
assert summary["samples"] == 10, summary["samples"]
assert summary["p"]["mean"] > 0 and summary["z"]["mean"] > 0
assert during > 1000, f"the GIL was held during the run: {during} counts"

# The same directory and settings: a finished run, summarised again.
again = jam.run(out, n=64, strain=0.2, rate=1e-2, transient=0.1, seed=3)
assert again == summary

# --- refusals: ValueError before running, RuntimeError (one line) from jam.
def raises(kind, call, *needles):
    try:
        call()
    except kind as e:
        message = str(e)
        assert "\n" not in message, message
        for needle in needles:
            assert needle in message, f"{needle!r} not in {message!r}"
        return message
    raise AssertionError(f"no {kind.__name__} from {call}")


raises(ValueError, lambda: jam.run(work / "x", n=64, nn=3, rate_=1), "nn", "rate_", "phi")
raises(ValueError, lambda: jam.run(work / "x", n=64.5), "n:", "64.5")
raises(ValueError, lambda: jam.run(work / "x", n=-1), "n:")
raises(ValueError, lambda: jam.run(work / "x", integrator=3), "integrator")
raises(ValueError, lambda: jam.run(work / "x", sample_every=0), "sample_every must be")
raises(ValueError, lambda: jam.run(work / "x", n=1), "n must be at least 2")
raises(ValueError, lambda: jam.run(work / "x", centres=0), "centres must be at least 1")
raises(ValueError, lambda: jam.run(work / "x", transient=2, strain=1),
       "transient (2) must be below strain (1)")
raises(ValueError, lambda: jam.run(work / "x", rate=math.nan), "rate")
raises(ValueError, lambda: jam.run(work / "x", threads=0), "threads must be at least 1")
raises(RuntimeError, lambda: jam.run(out, n=64, strain=0.3, rate=1e-2, transient=0.1, seed=3),
       "other parameters")
raises(RuntimeError, lambda: jam.run(work / "unstable", n=64, strain=0.2, transient=0.1, dt=5.0),
       "unstable", "dt")
raises(RuntimeError, lambda: jam.run(work / "y", n=64, strain=0.2, transient=0.1,
                                     from_=work / "missing.xyz"), "missing.xyz")

# --- read_frames: the run's last configuration.
def check_frame(frame):
    assert frame["n"] == summary["n"] == len(frame["x"]) == len(frame["id"]), frame["n"]
    assert frame["L"] == summary["L"], (frame["L"], summary["L"])
    assert abs(frame["strain"] - 0.2) < 1e-12 and frame["step"] == 100, frame["strain"]
    assert frame["shear_rate"] == 1e-2
    assert sorted(frame["id"]) == list(range(64))
    assert set(frame["species"]) == {0, 1}
    for s, d in zip(frame["species"], frame["diameter"]):
        assert d == (1.0 if s == 0 else 1.4), (s, d)
    assert all(0 <= v < frame["L"] for v in frame["x"] + frame["y"])
    assert 0 <= frame["lees_edwards_offset"] < frame["L"]
    assert (frame["vx"] is None) == (frame["vy"] is None)
    assert abs(frame["phi"] - 0.8433) < 1e-12, frame["phi"]


if not HAVE_NUMPY:
    raises(ImportError, lambda: jam.read_frames(out / "checkpoint.xyz"), "numpy")
    raises(ImportError, lambda: jam.load_run(out), "numpy")
    raises(ImportError, lambda: jam.correlations(out / "checkpoint.xyz"), "numpy")
frames = jam.read_frames(out / "checkpoint.xyz") if HAVE_NUMPY else []
assert len(frames) == (1 if HAVE_NUMPY else 0), len(frames)
for frame in frames:
    frame = {k: v.tolist() if hasattr(v, "tolist") else v for k, v in frame.items()}
    check_frame(frame)


# A run started from that frame keeps its box.
from_frame = jam.run(work / "from", n=64, strain=0.2, rate=1e-2, transient=0.1,
                     from_=out / "checkpoint.xyz", threads=1)
assert from_frame["L"] == summary["L"]

# --- statics of the same frame.
(st,) = jam.statics(out / "checkpoint.xyz")
t = st["pressure_tensor"]
assert st["frame"] == 0 and st["L"] == summary["L"]
assert st["P_xx"] == t[0][0] and st["P_yy"] == t[1][1] and st["P_xy"] == t[0][1]
assert abs(t[0][1] - t[1][0]) < 1e-12 * abs(t[0][0])
assert st["p"] == 0.5 * (st["P_xx"] + st["P_yy"]) and st["p"] > 0
assert st["sigma"] == -st["P_xy"]
assert st["E"] > 0 and 0 < st["z"] < 6
assert st["z"] == 2 * st["contacts"] / 64
assert type(st["rattlers"]) is int and 0 <= st["rattlers"] < 64
# The run sampled the same configuration at its last step (timeseries.csv),
# through its neighbour list rather than the cell grid: the same statics.
with open(out / "timeseries.csv") as f:
    last = list(csv.DictReader(f))[-1]
assert int(last["step"]) == st["step"] == 100, last["step"]
for key in ("E", "p", "P_xx", "P_yy", "P_xy", "sigma"):
    assert abs(float(last[key]) - st[key]) <= 1e-10 * abs(st[key]), (key, last[key], st[key])
assert float(last["z"]) == st["z"] and float(last["z_nr"]) == st["z_nr"]
assert int(last["rattlers"]) == st["rattlers"]

# --- file errors.
raises(FileNotFoundError, lambda: jam.statics(work / "missing.xyz"), "missing.xyz")
bad = work / "bad.xyz"
bad.write_text("2\nnot a header\n")
if HAVE_NUMPY:
    raises(FileNotFoundError, lambda: jam.read_frames(work / "missing.xyz"), "missing.xyz")
    raises(ValueError, lambda: jam.read_frames(bad), "bad.xyz", "line")
raises(ValueError, lambda: jam.statics(bad), "bad.xyz", "line")

# --- fit: exact exp2 and exp1 curves give back their parameters.
def close(a, b, tol=1e-8):
    return abs(a - b) <= tol * max(1.0, abs(b))


L = 150.0
x = [k * L / 300 for k in range(1, 300)]


def exp2(v, a, xi, b, ell):
    f = lambda u: a * math.exp(-u / xi) - b * math.exp(-u / ell)  # noqa: E731
    return f(v) + f(L - v)


truth = {"a": 1.0, "xi": 3.0, "b": 0.3, "ell": 15.0}
r = jam.fit(x, [exp2(v, **truth) for v in x], L)
assert r["model"] == "exp2" and r["status"] == [], (r["model"], r["status"])
for k, v in truth.items():
    assert close(r["params"][k], v), (k, r["params"])
assert r["box_length"] == L and r["outcome"]["model"] == "exp2"

L = 60.0
x = [k * L / 200 for k in range(1, 200)]
truth = {"a": 1.0, "xi": 4.0, "b_bar": 0.02}
g = [truth["a"] * (math.exp(-v / 4.0) + math.exp(-(L - v) / 4.0)) - truth["b_bar"] for v in x]
r = jam.fit(x, g, L)
assert r["model"] == "exp1" and r["status"] == [], (r["model"], r["status"])
for k, v in truth.items():
    assert close(r["params"][k], v), (k, r["params"])
assert r["outcome"]["why"]["exp2_rejected_because"], r["outcome"]["why"]

raises(ValueError, lambda: jam.fit(x, g[:-1], L), "g has length")
raises(ValueError, lambda: jam.fit(x[::-1], g, L), "increasing")

# --- Ctrl-C: a run stops with a checkpoint and raises KeyboardInterrupt; the
# same call continues it to the summary of a run never interrupted. The
# interrupt is sent when the run has started (its run.json exists), not after
# a fixed delay, and the run is long (about a second here) against the 50 ms
# at which jam.run checks for signals, so a fast machine cannot finish first.
long = work / "long"
settings = dict(n=512, strain=20, rate=1e-2, transient=0.1)


def _interrupt_once_started(run_dir):
    while not (run_dir / "run.json").exists():
        time.sleep(0.001)
    _thread.interrupt_main()


# A process started from a background job inherits SIGINT ignored, and then
# Python installs no KeyboardInterrupt handler and interrupt_main does
# nothing (seen: CI launched with `... &`): install Python's own handler.
signal.signal(signal.SIGINT, signal.default_int_handler)
threading.Thread(target=_interrupt_once_started, args=(long,), daemon=True).start()
try:
    jam.run(long, **settings)
except KeyboardInterrupt:
    pass
else:
    raise AssertionError("no KeyboardInterrupt")
assert (long / "checkpoint.json").exists() and not (long / "summary.json").exists()
(stopped,) = jam.statics(long / "checkpoint.xyz")
assert 0 < stopped["strain"] < 20, stopped["strain"]
resumed = jam.run(long, **settings)
reference = jam.run(work / "reference", **settings)
assert resumed == reference, "the resumed run differs from one never interrupted"
assert (long / "checkpoint.xyz").read_text() == (work / "reference" / "checkpoint.xyz").read_text()

print("python checks passed", "(with numpy)" if HAVE_NUMPY else "(without numpy: read_frames left to pytest)")
