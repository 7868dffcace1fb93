"""Shared helpers of the Python module's tests: the CLI of the same build,
the repository, and bit-exact comparisons."""
import os
import struct
import subprocess

import numpy as np
import pytest

SOURCE = os.environ.get("FLCTUNE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("FLCTUNE_CLI", os.path.join(SOURCE, "build", "bin", "flctune"))
EXAMPLES = os.environ.get("FLCTUNE_FUZZYLITE_EXAMPLES", "/usr/share/doc/fuzzylite/examples")
PAPER = os.path.join(SOURCE, "configs", "controllers", "paper_handmade.fll")


def cli(*args, check=True):
    """Runs the flctune CLI; returns the CompletedProcess (text)."""
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"flctune {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def bits(x):
    """The IEEE bits of each double (NaN kept apart from every number)."""
    a = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    return a.view(np.uint64)


def assert_same_bits(a, b):
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape
    both_nan = np.isnan(a) & np.isnan(b)
    differ = (bits(a) != bits(b)) & ~both_nan
    assert not differ.any(), f"{int(differ.sum())} values differ, first at {np.argwhere(differ)[0]}: {a[differ][0]!r} vs {b[differ][0]!r}"


def read_fld(path):
    """An FLD file: header of names, then rows."""
    with open(path) as f:
        names = f.readline().split()
        rows = [[float(v) for v in line.split()] for line in f if line.strip()]
    return names, np.array(rows, dtype=np.float64).reshape(len(rows), len(names))


def write_fld(path, names, rows):
    with open(path, "w") as f:
        f.write(" ".join(names) + "\n")
        for row in rows:
            f.write(" ".join(repr(float(v)) for v in row) + "\n")


@pytest.fixture(scope="session")
def flctune():
    import flctune as module
    return module
