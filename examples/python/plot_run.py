#!/usr/bin/env python3
"""Figures of a run directory (`flctune tune --out DIR` or Campaign.run)
with matplotlib, for papers: convergence (training best and validation of
the incumbent per generation), the membership functions of the template and
of the tuned controller, and trajectories of both on test scenarios.

  PYTHONPATH=build/python python3 examples/python/plot_run.py runs/quick --out figures --format pdf

Needs python3-matplotlib (Debian). Reads DIR/log.csv, DIR/campaign.toml,
DIR/best.fll; trajectories come from `flctune trace` (the CLI next to the
module, or --cli).
"""
import argparse
import csv
import os
import subprocess
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flctune  # noqa: E402

plt.rcParams.update({"font.size": 9, "axes.linewidth": 0.6, "lines.linewidth": 1.2, "savefig.bbox": "tight",
                     "figure.dpi": 150})


def convergence(run, out, fmt):
    with open(os.path.join(run, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    g = [int(r["generation"]) for r in rows]
    fig, ax = plt.subplots(figsize=(3.4, 2.4))
    ax.plot(g, [float(r["best"]) for r in rows], label="training best")
    val = [(int(r["generation"]), float(r["validation"])) for r in rows if r["validation"] not in ("", "nan")]
    if val:
        ax.plot(*zip(*val), "o-", ms=3, label="validation (incumbent)")
    ax.set_xlabel("generation")
    ax.set_ylabel("mean episode cost")
    ax.legend(frameon=False)
    fig.savefig(os.path.join(out, f"convergence.{fmt}"))
    plt.close(fig)


def memberships(template, tuned, out, fmt):
    """Each input's terms, hand-made dashed, tuned solid (Controller.membership)."""
    for var in template.input_names:
        lo, hi = template.input_range(var)
        x = np.linspace(lo, hi, 400)
        fig, ax = plt.subplots(figsize=(3.4, 1.8))
        for k, term in enumerate(template.terms(var)):
            ax.plot(x, template.membership(var, term, x), "--", color=f"C{k % 10}", lw=0.8)
            ax.plot(x, tuned.membership(var, term, x), "-", color=f"C{k % 10}", label=term)
        ax.set_xlabel(var)
        ax.set_ylim(-0.05, 1.05)
        ax.legend(frameon=False, fontsize=6, ncol=3)
        fig.savefig(os.path.join(out, f"mf_{var}.{fmt}"))
        plt.close(fig)


def draw_scene(ax, scene):
    """Obstacles (grey, at their start position), start and goal of a scenario dict (Scenarios[i])."""
    for o in scene["obstacles"]:
        if o["shape"] == "circle":
            ax.add_patch(plt.Circle(o["center"], o["radius_m"], color="0.6", lw=0))
        elif o["shape"] == "box":
            (cx, cy), (hw, hh), a = o["center"], o["half_size"], o["yaw_rad"]
            corners = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
            pts = [(cx + x * np.cos(a) - y * np.sin(a), cy + x * np.sin(a) + y * np.cos(a)) for x, y in corners]
            ax.add_patch(plt.Polygon(pts, color="0.6", lw=0))
        else:
            ax.plot([o["a"][0], o["b"][0]], [o["a"][1], o["b"][1]], color="0.4", lw=1)
    ax.plot(*scene["start"][:2], "k^", ms=4)
    ax.plot(*scene["goal"], "k*", ms=6)
    (x0, y0), (x1, y1) = scene["min_corner"], scene["max_corner"]
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


def trajectories(run, cli, count, out, fmt):
    with open(os.path.join(run, "campaign.toml"), "rb") as f:
        campaign = tomllib.load(f)
    test = campaign["scenarios"]["test"]
    template = campaign["template"]
    scenarios = flctune.scenarios(test)
    fig, axes = plt.subplots(1, count, figsize=(2.4 * count, 2.4), squeeze=False)
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(count):
            ax = axes[0][k]
            draw_scene(ax, scenarios[k])
            for label, controller, style in (("hand-made", template, "--"), ("tuned", os.path.join(run, "best_controller.toml"), "-")):
                if not os.path.exists(controller):
                    controller = os.path.join(run, "best.fll")
                path = os.path.join(tmp, f"{k}.csv")
                subprocess.run([cli, "trace", controller, "--scenarios", test, "--index", str(k), "-o", path], check=True,
                               capture_output=True)
                with open(path) as f:
                    rows = list(csv.DictReader(f))
                ax.plot([float(r["x_m"]) for r in rows], [float(r["y_m"]) for r in rows], style, label=label)
            ax.set_aspect("equal")
            ax.set_title(f"test scenario {k}", fontsize=8)
        axes[0][0].legend(frameon=False, fontsize=7)
    fig.savefig(os.path.join(out, f"trajectories.{fmt}"))
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run")
    p.add_argument("--out", default="figures")
    p.add_argument("--format", default="pdf", choices=["pdf", "svg", "png"])
    p.add_argument("--trajectories", type=int, default=3)
    p.add_argument("--cli", default=os.path.join(os.path.dirname(flctune.__file__), "..", "bin", "flctune"))
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    convergence(a.run, a.out, a.format)
    with open(os.path.join(a.run, "campaign.toml"), "rb") as f:
        template = tomllib.load(f)["template"]
    memberships(flctune.load(template), flctune.load(os.path.join(a.run, "best.fll")), a.out, a.format)
    if a.trajectories > 0:
        trajectories(a.run, a.cli, a.trajectories, a.out, a.format)
    print(f"figures in {a.out}/")


if __name__ == "__main__":
    main()
