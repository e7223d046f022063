#!/usr/bin/env bash
# The pytest tests of the Python package (crates/jam-py/tests/test_*.py):
# make (or reuse) a venv under target/tmp, `pip install ./crates/jam-py`
# (maturin, cargo's dev profile, below: a first build on its own takes
# minutes, later ones are incremental in the workspace's target/), pytest,
# numpy, mypy and pandas, then run pytest. Extra arguments go to pytest.
#
#   crates/jam-py/run_pytest.sh            # from anywhere in the workspace
#   JAM_PY_VENV=/tmp/venv crates/jam-py/run_pytest.sh -k observers
#
# PYTHON picks the interpreter that makes the venv (default python3,
# CPython >= 3.9). Needs network access to PyPI the first time (maturin,
# numpy, pytest, mypy, pandas); offline, an existing venv is reused as it is.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
venv=${JAM_PY_VENV:-$root/target/tmp/jam-py-venv}
python=${PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
py="$venv/bin/python"
# maturin's PEP 517 hooks run the `maturin` program from PATH.
export PATH="$venv/bin:$PATH"
if ! "$py" -c "import numpy, pytest, mypy, pandas, maturin" 2>/dev/null; then
    "$py" -m pip install --quiet --disable-pip-version-check numpy pytest mypy pandas maturin
fi
# The tests build with cargo's dev profile (root Cargo.toml: after
# `cargo test --workspace` its dependencies are already built; tests run at
# small N). Not `--profile test`: that builds the library as a test
# executable, which Python cannot load. MATURIN_PEP517_ARGS= (empty) tests
# the release build a user's `pip install ./crates/jam-py` makes.
export MATURIN_PEP517_ARGS=${MATURIN_PEP517_ARGS---profile dev}
start=$(date +%s)
# --no-build-isolation: the venv's maturin builds (no download per run);
# --force-reinstall --no-deps: the wheel of the current source, always.
"$py" -m pip install --quiet --disable-pip-version-check --no-build-isolation \
    --force-reinstall --no-deps "$here"
echo "run_pytest.sh: pip install ./crates/jam-py took $(( $(date +%s) - start )) s" >&2
cd "$here/tests"
exec "$py" -m pytest -q -p no:cacheprovider "$@"
