"""Controller.infer equals `flctune infer` bit for bit (fuzzylite examples,
the paper's controller), in every input form."""
import glob
import os

import numpy as np
import pytest

from conftest import EXAMPLES, PAPER, assert_same_bits, cli, read_fld, write_fld


def check_against_cli(flctune, path, tmp_path, n=300, seed=1):
    c = flctune.load(path)
    rng = np.random.default_rng(seed)
    # A wide spread around 0 (inside and beyond every example's ranges), 2% NaN.
    rows = rng.uniform(-1.0, 1.0, size=(n, len(c.input_names))) * rng.choice([0.5, 2.0, 10.0, 100.0], size=(1, len(c.input_names)))
    rows[rng.random(rows.shape) < 0.02] = np.nan
    data = tmp_path / "in.fld"
    write_fld(data, c.input_names, rows)
    out = tmp_path / "out.fld"
    cli("infer", str(path), "--data", str(data), "-o", str(out))
    names, table = read_fld(out)
    assert names == c.input_names + c.output_names
    expected = table[:, len(c.input_names):]
    assert_same_bits(c.infer(rows), expected)
    return c, rows, expected


def test_paper_controller_bit_for_bit(flctune, tmp_path):
    c, rows, expected = check_against_cli(flctune, PAPER, tmp_path, n=2000)
    # One row, and the dict form, give the same values.
    assert_same_bits(c.infer(rows[0]), expected[0])
    d = c.infer({name: rows[:, j] for j, name in enumerate(c.input_names)})
    assert list(d) == c.output_names
    for j, name in enumerate(c.output_names):
        assert_same_bits(d[name], expected[:, j])
    scalar = c.infer({name: float(rows[3, j]) for j, name in enumerate(c.input_names)})
    assert_same_bits([scalar[n] for n in c.output_names], expected[3])


def fuzzylite_examples():
    return sorted(glob.glob(os.path.join(EXAMPLES, "**", "*.fll"), recursive=True))


@pytest.mark.skipif(not fuzzylite_examples(), reason=f"fuzzylite examples not installed at {EXAMPLES}")
def test_fuzzylite_examples_bit_for_bit(flctune, tmp_path):
    checked = 0
    for k, path in enumerate(fuzzylite_examples()):
        try:
            flctune.load(path)
        except flctune.ParseError as e:
            assert "Function" in str(e), str(e)  # our one documented gap: fuzzylite's Function term
            continue
        d = tmp_path / str(k)
        d.mkdir()
        check_against_cli(flctune, path, d, n=200, seed=k)
        checked += 1
    assert checked >= 20


def test_bad_shapes_raise(flctune):
    c = flctune.load(PAPER)
    with pytest.raises(ValueError, match="expected 6 columns, found 2"):
        c.infer(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="missing keys: goal_heading"):
        c.infer({n: 0.0 for n in c.input_names if n != "goal_heading"})
