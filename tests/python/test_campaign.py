"""flctune.Campaign: the campaign's own objective, and run() = `flctune tune`."""
import json
import os

import numpy as np
import pytest

from conftest import SOURCE, assert_same_bits, cli

TINY = os.path.join(SOURCE, "tests", "fixtures", "apps", "tiny.toml")


def decode_hex(h):
    return float.fromhex(h)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli") / "run"
    cli("tune", TINY, "--out", str(d), "--quiet", "--threads", "1")
    return d


def test_bounds_names_and_template(flctune):
    c = flctune.Campaign(TINY)
    lower, upper = c.bounds
    assert len(lower) == len(upper) == c.dimension == len(c.gene_names)
    assert (lower <= c.template_genome).all() and (c.template_genome <= upper).all()


def test_costs_equal_the_campaigns_own(flctune, cli_run):
    c = flctune.Campaign(TINY)
    summary = json.load(open(cli_run / "summary.json"))
    # The template's validation cost as the campaign computed it.
    assert c.validation_cost(c.template_genome) == summary["template_validation_cost"]
    best = json.load(open(cli_run / "best_genome.json"))
    genome = np.array([decode_hex(g["hex"]) for g in best["genes"]])
    assert [g["name"] for g in best["genes"]] == c.gene_names
    assert c.validation_cost(genome) == decode_hex(best["validation_cost"])
    # The training costs of the checkpointed generation's population.
    ckpt = json.load(open(cli_run / "checkpoint.json"))
    pop, fit, gen = population_of(ckpt)
    got = c.training_cost(pop, generation=gen)
    assert_same_bits(got, fit)
    # A batch is the same as its genomes one by one (common random numbers).
    assert c.training_cost(pop[1], generation=gen) == got[1]


def population_of(ckpt):
    """(genomes, fitness, generation) of the optimizer's last population in the checkpoint (hex floats)."""
    state = ckpt["optimizer"]
    xs = np.array([[decode_hex(v) for v in genome] for genome in state["population"]])
    fs = np.array([decode_hex(v) for v in state["fitness"]])
    return xs, fs, int(state["generation"])


def test_decode_gives_best_fll(flctune, cli_run, tmp_path):
    c = flctune.Campaign(TINY)
    best = json.load(open(cli_run / "best_genome.json"))
    genome = np.array([decode_hex(g["hex"]) for g in best["genes"]])
    c.decode(genome).export(str(tmp_path / "best.fll"), "fll")
    assert open(tmp_path / "best.fll").read() == open(cli_run / "best.fll").read()


# Wall-clock values (log.csv's elapsed_s, summary.json's timings, the log rows of history.jsonl and
# checkpoint.json, and the checksums over them) differ between any two runs.
def without_clock(name, text):
    if name == "log.csv":
        return "\n".join(",".join(line.split(",")[:-1]) for line in text.splitlines())
    if name == "history.jsonl":  # ["log", ..., elapsed_s, incumbent], ["generation", ..., elapsed_s]
        records = [json.loads(line) for line in text.splitlines()]
        return [r[:7] + r[8:] if r[0] == "log" else r[:-1] if r[0] == "generation" else r for r in records]
    if name in ("summary.json", "checkpoint.json"):
        j = json.loads(text)

        def strip(node):
            if isinstance(node, dict):
                # checkpoint.json's campaign.log rows are log.csv's: elapsed_s last.
                return {k: ([row[:-1] for row in v] if k == "log" else strip(v)) for k, v in node.items()
                        if not (k.endswith("_s") or "per_s" in k or
                                k in ("throughput", "share_outside_rollouts", "checksum", "history"))}
            if isinstance(node, list):
                return [strip(v) for v in node]
            return node
        return strip(j)
    return text


def test_run_equals_cli_tune_byte_for_byte(flctune, cli_run, tmp_path):
    out = tmp_path / "run"
    r = flctune.Campaign(TINY, threads=1).run(str(out))  # threads is written in campaign.toml
    assert r["finished"] and r["run_dir"] == str(out)
    names = sorted(os.listdir(cli_run))
    assert sorted(os.listdir(out)) == names
    for name in names:
        a, b = cli_run / name, out / name
        if a.is_dir() or name == ".lock":  # .lock holds the writer's pid (run-directory lock)
            continue
        ta, tb = a.read_bytes(), b.read_bytes()
        if name in ("log.csv", "history.jsonl", "summary.json", "checkpoint.json", "report.md"):
            assert without_clock(name, ta.decode()) == without_clock(name, tb.decode()), name
        else:
            assert ta == tb, f"{name} differs"
    with pytest.raises(RuntimeError, match="exists"):
        flctune.Campaign(TINY).run(str(out))
