"""`flctune export --format c`: strict C99, the same numbers as `flctune infer`
and NavigationController, no heap, and clear refusals."""
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import PAPER, SOURCE, assert_same_bits, cli, read_fld, write_fld

CC = shutil.which("cc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc) on PATH")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
DRIVER = os.path.join(os.path.dirname(__file__), "c_driver.c")
# What the exported code may call: <math.h> only.
MATH = {"exp", "pow", "fabs", "remainder", "atan", "atan2", "cos", "sin", "sqrt", "log", "floor", "hypot", "fmod"}
# ... and what the compiler itself may call: gcc -O2 joins cos(a) and sin(a)
# into glibc's sincos (the same doubles), and turns the state's fill loops
# and struct copies into memset/memcpy, which every C environment, a
# freestanding one included, provides. No allocation either way.
MATH |= {"sincos", "memset", "memcpy"}


def build(tmp_path, controller, name, command=True):
    out = tmp_path / "c"
    cli("export", controller, "--format", "c", "-o", str(out), "--name", name)
    header, source = out / f"{name}.h", out / f"{name}.c"
    assert header.exists() and source.exists()
    obj = tmp_path / f"{name}.o"
    subprocess.run([CC, *STRICT, "-O2", "-c", str(source), "-o", str(obj)], check=True, capture_output=True, text=True)
    undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout.split()
    symbols = {s for s in undefined if s not in ("U", "w")}
    assert symbols <= MATH, f"the export calls more than <math.h>: {symbols - MATH}"
    exe = tmp_path / f"{name}_driver"
    defs = [f"-DNAME={name}", f'-DCONTROLLER_HEADER="{header}"'] + (["-DHAS_COMMAND"] if command else [])
    subprocess.run([CC, "-O2", *defs, DRIVER, str(obj), "-lm", "-o", str(exe)], check=True, capture_output=True, text=True)
    return exe


def run(exe, args, text):
    r = subprocess.run([str(exe), *args], input=text, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return np.array([[float.fromhex(v) for v in line.split()] for line in r.stdout.splitlines()])


def test_paper_infer_matches_cli_on_10000_random_inputs(tmp_path):
    exe = build(tmp_path, PAPER, "paper")
    rng = np.random.default_rng(7)
    n = 10000
    lo = np.array([-0.5, -4.0, -0.5, -0.5, -0.5, -0.5])
    hi = np.array([12.0, 4.0, 4.0, 4.0, 4.0, 4.0])
    rows = lo + (hi - lo) * rng.random((n, 6))
    rows[rng.random(rows.shape) < 0.01] = np.nan
    names = ["goal_distance", "goal_heading", "sector_left", "sector_center", "sector_right", "obstacle_distance"]
    data = tmp_path / "in.fld"
    write_fld(data, names, rows)
    cli("infer", PAPER, "--data", str(data), "-o", str(tmp_path / "out.fld"))
    header, table = read_fld(tmp_path / "out.fld")
    assert header[:6] == names
    expected = table[:, 6:]
    got = run(exe, ["infer", "6", str(expected.shape[1])], "\n".join(" ".join(v.hex() for v in r) for r in rows) + "\n")
    finite = np.isfinite(expected)
    assert (np.isnan(got) == np.isnan(expected)).all()
    assert np.max(np.abs(got[finite] - expected[finite])) <= 1e-12
    # In fact bit for bit (the same operations in the same order, hex literals).
    assert_same_bits(got, expected)


def test_fuzzylite_takagi_sugeno_example_matches_cli(tmp_path):
    path = "/usr/share/doc/fuzzylite/examples/takagi-sugeno/SimpleDimmer.fll"
    if not os.path.exists(path):
        pytest.skip("fuzzylite examples not installed")
    exe = build(tmp_path, path, "dimmer", command=False)
    rows = np.linspace(-0.1, 1.1, 241).reshape(-1, 1)
    write_fld(tmp_path / "in.fld", ["Ambient"], rows)
    cli("infer", path, "--data", str(tmp_path / "in.fld"), "-o", str(tmp_path / "out.fld"))
    _, table = read_fld(tmp_path / "out.fld")
    got = run(exe, ["infer", "1", "1"], "\n".join(v.hex() for v in rows[:, 0]) + "\n")
    assert_same_bits(got, table[:, 1:])


def traces(tmp_path, controller, scenarios, count):
    """Recorded episodes of `flctune trace`: (observations, commands) per episode."""
    out = []
    for k in range(count):
        csv = tmp_path / f"trace{k}.csv"
        cli("trace", controller, "--scenarios", scenarios, "--index", str(k), "-o", str(csv))
        with open(csv) as f:
            header = f.readline().strip().split(",")
            rows = np.array([[float(v) for v in line.strip().split(",")] for line in f if line.strip()])
        col = {h: i for i, h in enumerate(header)}
        obs = rows[:, [col[c] for c in ("goal_distance_m", "goal_heading_rad", "sector_left_m", "sector_center_m",
                                         "sector_right_m", "obstacle_distance_m")]]
        out.append((obs, rows[:, [col["cmd_v_mps"], col["cmd_w_radps"]]]))
    return out


def test_command_matches_navigation_controller_on_recorded_traces(tmp_path, flctune):
    exe = build(tmp_path, PAPER, "paper")
    episodes = traces(tmp_path, PAPER, "room:count=6,seed=3,obstacle_count=20", 6)
    # Readings the sensor reported invalid (NaN) are part of the traces; add
    # bursts of NaN (blind spot, then out of range) to one more episode.
    obs, _ = episodes[0]
    burst = obs.copy()
    burst[10:60, 2:6] = np.nan
    burst[100:103, 0:2] = np.nan
    episodes.append((burst, None))
    text = ""
    for obs, _ in episodes:
        text += "reset\n" + "\n".join(" ".join(v.hex() for v in r) for r in obs) + "\n"
    got = run(exe, ["command"], text)
    nan_steps = sum(int(np.isnan(o[:, 2:]).any(axis=1).sum()) for o, _ in episodes)
    assert nan_steps > 50
    k = 0
    c = flctune.load(PAPER)
    for obs, recorded in episodes:
        mine = got[k:k + len(obs)]
        k += len(obs)
        if recorded is not None:
            assert_same_bits(mine, recorded)  # the episode's own NavigationController
        c.reset()
        keys = ["goal_distance", "goal_heading", "sector_left", "sector_center", "sector_right", "obstacle_distance"]
        ref = c.command({key: obs[:, j] for j, key in enumerate(keys)})
        assert_same_bits(mine, np.stack([ref["v"], ref["w"]], axis=1))


def test_heap_trap_fires(tmp_path):
    """The no-heap check can fail: a driver that allocates while armed aborts."""
    src = tmp_path / "alloc.c"
    src.write_text(open(DRIVER).read().replace("armed = 1;\n      FN(_infer_r)", "armed = 1;\n      { void* volatile p = malloc(8); free(p); }\n      FN(_infer_r)"))
    out = tmp_path / "c"
    cli("export", PAPER, "--format", "c", "-o", str(out), "--name", "paper")
    exe = tmp_path / "alloc"
    subprocess.run([CC, "-O2", "-DNAME=paper", f'-DCONTROLLER_HEADER="{out / "paper.h"}"', str(src), str(out / "paper.c"),
                    "-lm", "-o", str(exe)], check=True, capture_output=True)
    r = subprocess.run([str(exe), "infer", "6", "5"], input="1 0 3 3 3 3\n", capture_output=True, text=True)
    assert r.returncode != 0 and "heap use inside the controller" in r.stderr


def test_pipeline_stages_compile_strictly_and_call_only_math(tmp_path):
    """The perception and guidance stages (control/export_c_stages.hpp) are C99 with
    <math.h> only; that they compute what the C++ computes is tests/c_export."""
    for controller in ("handmade_memory", "handmade_map", "handmade_online"):
        path = os.path.join(SOURCE, "configs", "controllers", controller + ".toml")
        build(tmp_path / controller, path, controller, command=False)
        header = (tmp_path / controller / "c" / f"{controller}.h").read_text()
        assert "In front of it, in this order:" in header
        assert ("plan_xy" in header) == (controller != "handmade_memory")
        assert "ray_m" in header


def test_unsupported_stages_and_engines_are_refused(tmp_path):
    r = cli("export", os.path.join(SOURCE, "configs", "controllers", "dwa.toml"), "--format", "c", "-o",
            str(tmp_path / "x"), check=False)
    assert r.returncode == 1 and "C export" in r.stderr and "DWA" in r.stderr, r.stderr
    assert not (tmp_path / "x").exists()
    mamdani = "/usr/share/doc/fuzzylite/examples/mamdani/SimpleDimmer.fll"
    if os.path.exists(mamdani):
        r = cli("export", mamdani, "--format", "c", "-o", str(tmp_path / "y"), check=False)
        assert r.returncode == 1 and "is not supported" in r.stderr and "Power" in r.stderr, r.stderr
    r = cli("export", PAPER, "--format", "c", "-o", str(tmp_path / "z"), "--name", "9bad", check=False)
    assert r.returncode == 1 and "not a C identifier" in r.stderr
