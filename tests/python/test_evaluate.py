"""flctune.evaluate returns exactly `flctune eval --json` (20 scenarios)."""
import json
import os

import pytest

from conftest import PAPER, SOURCE, cli

SET = "room:count=20,seed=5,obstacle_count=15"


def cli_eval(tmp_path, controller, scenarios, *extra):
    out = tmp_path / "eval.json"
    cli("eval", controller, "--scenarios", scenarios, "--json", str(out), "--quiet", *extra)
    with open(out) as f:
        return json.load(f)


def test_evaluate_equals_cli_json(flctune, tmp_path):
    expected = cli_eval(tmp_path, PAPER, SET)
    got = flctune.evaluate(flctune.load(PAPER), flctune.scenarios(SET))
    assert got == expected
    assert got["aggregates"]["episodes"] == 20 and len(got["episodes"]) == 20


def test_evaluate_options_equal_cli_options(flctune, tmp_path):
    expected = cli_eval(tmp_path, PAPER, SET, "--seed", "9", "--no-noise", "--threads", "1")
    got = flctune.evaluate(flctune.load(PAPER), flctune.scenarios(SET), seed=9, threads=2, noise=False)
    assert got == expected  # threads never change a result


def test_evaluate_with_pipeline_equals_cli(flctune, tmp_path):
    controller = os.path.join(SOURCE, "configs", "controllers", "handmade_memory.toml")
    s = "room:count=5,seed=8,obstacle_count=15"
    assert flctune.evaluate(flctune.load(controller), flctune.scenarios(s)) == cli_eval(tmp_path, controller, s)


def test_scenarios_object(flctune):
    s = flctune.scenarios(SET)
    assert len(s) == 20 and s.spec == SET and len(s.names) == 20
    scene = s[3]
    assert scene["name"] == s.names[3] and s[-1]["name"] == s.names[19]
    assert len(scene["obstacles"]) >= 15 and {o["shape"] for o in scene["obstacles"]} <= {"box", "circle", "segment"}
    (x0, y0), (x1, y1) = scene["min_corner"], scene["max_corner"]
    assert x0 <= scene["goal"][0] <= x1 and y0 <= scene["start"][1] <= y1
    with pytest.raises(IndexError):
        s[20]
