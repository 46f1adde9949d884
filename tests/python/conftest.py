import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("QBAL_BUILD_DIR", ROOT / "build" / "ci"))
LEO_PROBLEM = ROOT / "problems" / "leo_least_peak.toml"


@pytest.fixture(scope="session")
def cli():
    """Runs the qbal binary of the same build; returns its stdout (checks the exit status)."""
    binary = BUILD / "qbal"
    assert binary.exists(), f"{binary}: build the CLI first"

    def run(*args, json_output=False):
        out = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, check=True).stdout
        return json.loads(out) if json_output else out

    return run
