"""The stubs: jam.pyi and py.typed are installed, name every function of the
module, and type-check a small user with mypy --strict."""

import inspect
import os
import subprocess
import sys

import pytest

import jam

HERE = os.path.dirname(os.path.abspath(__file__))


def test_stubs_are_installed_and_complete():
    package = os.path.dirname(jam.__file__)
    stub = os.path.join(package, "__init__.pyi")
    assert os.path.exists(stub), f"no stubs in {package}"
    assert os.path.exists(os.path.join(package, "py.typed"))
    text = open(stub).read()
    public = [n for n in dir(jam) if not n.startswith("_") and n != "jam"]
    for name in public:
        obj = getattr(jam, name)
        if callable(obj):
            assert f"def {name}(" in text or f"class {name}" in text, name
            assert inspect.getdoc(obj), f"jam.{name} has no docstring"


def test_mypy_strict_accepts_an_example():
    pytest.importorskip("mypy")
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental",
         os.path.join(HERE, "stub_example.py")],
        capture_output=True, text=True, cwd=HERE)
    assert out.returncode == 0, out.stdout + out.stderr
