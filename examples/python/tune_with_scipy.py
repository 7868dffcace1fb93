#!/usr/bin/env python3
"""Tune a campaign's controller with scipy's differential evolution on the
campaign's own training objective (flctune.Campaign.training_cost), then
report the validation cost of the result next to the hand-made template's
and write the tuned controller.

  PYTHONPATH=build/python python3 examples/python/tune_with_scipy.py \\
      configs/campaigns/quick.toml --maxiter 20 --out tuned.fll

Needs python3-scipy (Debian). Each generation of differential evolution is
one batch (vectorized=True): its genomes share the generation's scenarios
and sensor noise (common random numbers), exactly as flctune's own
optimizers evaluate a population; the GIL is released while it runs.
"""
import argparse

import numpy as np
from scipy.optimize import differential_evolution

import flctune


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("campaign")
    p.add_argument("--maxiter", type=int, default=20)
    p.add_argument("--popsize", type=int, default=8, help="scipy's popsize: population = popsize x genes")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="tuned.fll", help="the tuned rule set (.fll) or controller (.toml)")
    a = p.parse_args()

    campaign = flctune.Campaign(a.campaign)
    lower, upper = campaign.bounds
    generation = [0]

    def batch_cost(x):
        # scipy passes the population as (genes, population); one generation per call.
        costs = campaign.training_cost(np.ascontiguousarray(x.T), generation=generation[0])
        generation[0] += 1
        return costs

    def report(xk, convergence):
        print(f"generation {generation[0]:3d}  incumbent validation {campaign.validation_cost(xk):.4f}", flush=True)

    result = differential_evolution(batch_cost, list(zip(lower, upper)), maxiter=a.maxiter, popsize=a.popsize,
                                    seed=a.seed, vectorized=True, updating="deferred", polish=False,
                                    x0=campaign.template_genome, callback=report)
    template = campaign.validation_cost(campaign.template_genome)
    tuned = campaign.validation_cost(result.x)
    print(f"validation cost: hand-made {template:.4f}, tuned {tuned:.4f} (scipy nfev {result.nfev})")
    fmt = "toml" if a.out.endswith(".toml") else a.out.rsplit(".", 1)[-1]
    campaign.decode(result.x).export(a.out, fmt)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
