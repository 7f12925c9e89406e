"""Shared paths and helpers of the Python front's tests."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SMALL = REPO / "reference" / "small"


@pytest.fixture(scope="session")
def rheodem_bin():
    """The `rheodem` binary of this checkout (ci/test.sh builds it first; RHEODEM_BIN overrides)."""
    default = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "release" / "rheodem"
    path = Path(os.environ.get("RHEODEM_BIN", default))
    if not path.is_file():
        pytest.fail(f"no rheodem binary at {path}: run `cargo build --release` first or set RHEODEM_BIN")
    return path


def rheodem_run(binary, scene, out):
    """`rheodem run SCENE --out OUT`; returns the rows of OUT/timeseries.csv as dicts of floats."""
    subprocess.run([str(binary), "run", str(scene), "--out", str(out)], check=True, capture_output=True)
    lines = (Path(out) / "timeseries.csv").read_text().splitlines()
    header = lines[0].split(",")
    return [dict(zip(header, map(float, line.split(",")))) for line in lines[1:]]


def bits(a):
    """An array's float64 values as integers, to compare bit for bit (and NaN with NaN)."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)
