"""docs/reproduction.json is what docs/reproduction_json.py makes from the
committed tables under docs/data/chain-65536 (issue 18: every number in it
from a committed script): a table added or refitted without regenerating
the JSON, or a number edited by hand, fails here."""
import json
import pathlib
import subprocess
import sys

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"


def test_reproduction_json_is_the_scripts_output():
    out = subprocess.run([sys.executable, str(DOCS / "reproduction_json.py")],
                         capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == json.loads((DOCS / "reproduction.json").read_text()), (
        "docs/reproduction.json is stale: python3 docs/reproduction_json.py > docs/reproduction.json")
