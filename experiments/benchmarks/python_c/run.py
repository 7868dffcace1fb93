#!/usr/bin/env python3
"""Speed of the C export and of the Python module (issue 14), as ratios
against the C++ reference measured in the same run:

  command   C `paper_command` (flctune export --format c, cc -O3 -std=c99)
            vs core::NavigationController::Evaluate (the compiled evaluator,
            c++ -O3 against the build tree's libflctune_core.a), ns per step
            on recorded episode observations (flctune trace), median of 5.
  evaluate  flctune.evaluate (load + scenarios + evaluate, in process) vs
            `flctune eval --json` (the whole process), episodes per second,
            median of alternating runs.

Usage (from the repository, after `make`):
  PYTHONPATH=build/python nice -n 19 /usr/bin/python3 experiments/benchmarks/python_c/run.py
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
HERE = os.path.dirname(os.path.abspath(__file__))
CLI = os.path.join(ROOT, "build", "bin", "flctune")
PAPER = os.path.join(ROOT, "configs", "controllers", "paper_handmade.fll")


def sh(*args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, **kw).stdout


def observations(tmp, episodes):
    text = ""
    for k in range(episodes):
        csv = os.path.join(tmp, f"t{k}.csv")
        sh(CLI, "trace", PAPER, "--scenarios", "room:count=20,seed=3,obstacle_count=20", "--index", str(k), "-o", csv)
        with open(csv) as f:
            header = f.readline().strip().split(",")
            cols = [header.index(c) for c in ("goal_distance_m", "goal_heading_rad", "sector_left_m", "sector_center_m",
                                               "sector_right_m", "obstacle_distance_m")]
            text += "reset\n"
            for line in f:
                v = line.strip().split(",")
                text += " ".join(float(v[c]).hex() for c in cols) + "\n"
    path = os.path.join(tmp, "obs.txt")
    with open(path, "w") as f:
        f.write(text)
    return path, text.count("\n") - episodes


def bench_command(tmp):
    obs, steps = observations(tmp, 20)
    cdir = os.path.join(tmp, "c")
    sh(CLI, "export", PAPER, "--format", "c", "-o", cdir, "--name", "paper")
    c_exe = os.path.join(tmp, "c_bench")
    sh("cc", "-std=c99", "-O3", "-I", cdir, os.path.join(HERE, "c_command_bench.c"), os.path.join(cdir, "paper.c"), "-lm",
       "-o", c_exe)
    cpp_exe = os.path.join(tmp, "cpp_bench")
    sh("c++", "-std=c++17", "-O3", "-DNDEBUG", "-I", os.path.join(ROOT, "core", "include"), "-I",
       os.path.join(ROOT, "build", "generated"), os.path.join(HERE, "cpp_command_bench.cpp"),
       os.path.join(ROOT, "build", "lib", "libflctune_core.a"), "-o", cpp_exe)
    repeats = "40"
    c_ns, cpp_ns = [], []
    for _ in range(3):  # alternate, then the median of the three medians
        c_out = sh(c_exe, obs, repeats).split()
        cpp_out = sh(cpp_exe, PAPER, obs, repeats).split()
        assert c_out[1] == cpp_out[1], f"checksums differ: C {c_out[1]}, C++ {cpp_out[1]}"
        c_ns.append(float(c_out[0]))
        cpp_ns.append(float(cpp_out[0]))
    c, cpp = statistics.median(c_ns), statistics.median(cpp_ns)
    return {"steps": steps, "c_ns_per_step": c, "cpp_ns_per_step": cpp, "c_over_cpp": c / cpp}


def bench_evaluate(tmp):
    sys.path.insert(0, os.path.join(ROOT, "build", "python"))
    import flctune
    spec = "room:count=200,seed=21,obstacle_count=20"
    cli_s, py_s = [], []
    for k in range(3):
        out = os.path.join(tmp, f"e{k}.json")
        t0 = time.perf_counter()
        sh(CLI, "eval", PAPER, "--scenarios", spec, "--json", out, "--quiet")
        cli_s.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        result = flctune.evaluate(flctune.load(PAPER), flctune.scenarios(spec))
        py_s.append(time.perf_counter() - t0)
        with open(out) as f:
            assert json.load(f) == result
    n = 200
    cli_eps, py_eps = n / statistics.median(cli_s), n / statistics.median(py_s)
    return {"episodes": n, "cli_episodes_per_s": cli_eps, "python_episodes_per_s": py_eps,
            "python_over_cli": py_eps / cli_eps}


def main():
    with tempfile.TemporaryDirectory() as tmp:
        command = bench_command(tmp)
        evaluate = bench_evaluate(tmp)
    print(json.dumps({"command": command, "evaluate": evaluate}, indent=2))
    print(f"command: C {command['c_ns_per_step']:.1f} ns/step, C++ {command['cpp_ns_per_step']:.1f} ns/step, "
          f"C/C++ = {command['c_over_cpp']:.2f} (target <= 1.5)")
    print(f"evaluate: Python {evaluate['python_episodes_per_s']:.1f} episodes/s, CLI {evaluate['cli_episodes_per_s']:.1f}, "
          f"Python/CLI = {evaluate['python_over_cli']:.3f} (target >= 0.95)")


if __name__ == "__main__":
    main()
