"""Bad paths, files and genomes raise Python exceptions with flctune's message."""
import os

import numpy as np
import pytest

from conftest import PAPER, SOURCE, cli

TINY = os.path.join(SOURCE, "tests", "fixtures", "apps", "tiny.toml")


def test_missing_file_is_a_parse_error_with_the_path(flctune, tmp_path):
    missing = str(tmp_path / "nope.fll")
    with pytest.raises(flctune.ParseError) as e:
        flctune.load(missing)
    cli_message = cli("infer", missing, "--data", missing, check=False).stderr.strip()
    assert cli_message == "flctune: " + str(e.value)
    assert e.value.file == missing and str(e.value).startswith(missing + ":")
    assert isinstance(e.value, ValueError)


def test_bad_file_carries_file_line_message(flctune, tmp_path):
    bad = tmp_path / "bad.fll"
    bad.write_text("Engine: x\nInputVariable: a\n  range: 1 oops\n")
    with pytest.raises(flctune.ParseError) as e:
        flctune.load(str(bad))
    assert e.value.line == 3 and str(e.value).startswith(f"{bad}:3: ")
    r = cli("export", str(bad), "--format", "fll", check=False)
    assert r.returncode == 1 and r.stderr.strip() == "flctune: " + str(e.value)


def test_bad_campaign_and_scenarios(flctune, tmp_path):
    camp = tmp_path / "c.toml"
    camp.write_text(open(TINY).read().replace('seed = 7', 'seed = 7\nbogus_key = 1').replace("../../../", SOURCE + "/"))
    with pytest.raises(flctune.ParseError) as e:
        flctune.Campaign(str(camp))
    r = cli("tune", str(camp), "--out", str(tmp_path / "out"), check=False)
    assert r.returncode == 1 and r.stderr.strip() == "flctune: " + str(e.value)
    assert ":" in str(e.value) and "bogus_key" in str(e.value)
    with pytest.raises((flctune.ParseError, ValueError)):
        flctune.scenarios("room:count=nope")


def test_bad_genomes_raise(flctune):
    c = flctune.Campaign(TINY)
    with pytest.raises(ValueError, match=f"expected {c.dimension} columns, found 3"):
        c.training_cost(np.zeros((2, 3)))
    g = c.template_genome.copy()
    g[0] = 7.0
    with pytest.raises(ValueError, match=r"gene 0 \(.*\) = 7.0+ is outside its bounds"):
        c.training_cost(g)
    g[0] = np.nan
    with pytest.raises(ValueError, match="outside its bounds"):
        c.decode(g)


def test_command_without_navigation_schema_raises(flctune):
    path = "/usr/share/doc/fuzzylite/examples/takagi-sugeno/SimpleDimmer.fll"
    if not os.path.exists(path):
        pytest.skip("fuzzylite examples not installed")
    with pytest.raises(ValueError, match="navigation schema"):
        flctune.load(path).command({"goal_distance": 1.0})
