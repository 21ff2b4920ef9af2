"""Parameter files (docs/formats.md), atomic writes and the command line."""
from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

from ics import ICError, glass, hdf5_ic
from toolbox.atomic import atomic_path, write_text
from ics.cli import main
from ics.glass import crossing_time
from ics.grid import make_grid
from ics.hdf5_ic import read_particles, write_ic
from ics.params import to_yaml

from .conftest import REPO, make_glass_file

SECTIONS = {
    "Scheme": {"name", "kernel"},
    "SPH": {"resolution_eta", "CFL_condition"},
    "TimeIntegration": {"time_begin", "time_end", "dt_min", "dt_max", "timestep_limiter"},
    "InitialConditions": {"file_name", "periodic"},
    "Snapshots": {"basename", "output_dir", "output_list"},
    "Statistics": {"delta_time"},
    "Relaxation": {"damping_time"},
    "Gravity": {"enabled", "G", "softening"},
}


def _load(path) -> dict:
    with open(path, encoding="utf-8") as handle:
        data = yaml.safe_load(handle)
    assert set(data) == set(SECTIONS)
    for section, keys in SECTIONS.items():
        assert keys <= set(data[section]), section
    for key in ("time_begin", "time_end", "dt_min", "dt_max"):
        assert isinstance(data["TimeIntegration"][key], float)
    assert isinstance(data["TimeIntegration"]["timestep_limiter"], bool)
    assert isinstance(data["InitialConditions"]["periodic"], bool)
    assert all(isinstance(t, float) for t in data["Snapshots"]["output_list"])
    assert data["SPH"]["CFL_condition"] == 0.1
    return data


def _ic_of(params_path, data) -> str:
    return os.path.normpath(os.path.join(os.path.dirname(params_path),
                                         data["InitialConditions"]["file_name"]))


def _run(*args: str) -> int:
    return main([str(a) for a in args])


def test_product_params(tmp_path) -> None:
    g16 = make_glass_file(str(tmp_path), 16)
    g8 = make_glass_file(str(tmp_path), 8)
    pdir = tmp_path / "runs" / "x"
    cases = {
        "sedov": (["--glass", g16, "--n", "16"], 0.05, 1e-9, 1e-2, True, True),
        "gresho": (["--glass", g16, "--n", "16"], 1.0, None, 1e-2, False, True),
        "sod": (["--glass-high", g16, "--glass-low", g8, "--n", "8"], 0.2, None, 1e-2, True, True),
        "evrard": (["--n", "6"], 0.8, 1e-7, 1e-3, False, False),
    }
    for name, (extra, t_end, dt_min, dt_max, limiter, periodic) in cases.items():
        ic = tmp_path / "ics" / f"{name}.hdf5"
        params = pdir / f"{name}.yml"
        assert _run(name, *extra, "--out-ic", ic, "--out-params", params,
                    "--scheme", "anarchy-pu", "--kernel", "quintic-spline",
                    "--output-dir", "snaps") == 0
        data = _load(params)
        assert _ic_of(params, data) == str(ic)
        assert data["InitialConditions"]["file_name"] == f"../../ics/{name}.hdf5"
        assert data["Scheme"] == {"name": "anarchy-pu", "kernel": "quintic-spline"}
        assert data["SPH"]["resolution_eta"] == 1.2348
        ti = data["TimeIntegration"]
        assert (ti["time_begin"], ti["time_end"], ti["dt_max"], ti["timestep_limiter"]) == (
            0.0, t_end, dt_max, limiter)
        if dt_min is not None:
            assert ti["dt_min"] == dt_min
        assert data["InitialConditions"]["periodic"] is periodic
        assert data["Snapshots"]["basename"] == name
        assert data["Snapshots"]["output_dir"] == "snaps"
        assert all(0 < t <= t_end for t in data["Snapshots"]["output_list"])
        assert data["Relaxation"]["damping_time"] == 0.0
        assert data["Gravity"]["enabled"] is (name == "evrard")
    gresho = _load(pdir / "gresho.yml")
    assert gresho["Snapshots"]["output_list"] == pytest.approx([0.1 * k for k in range(1, 11)])
    evrard = _load(pdir / "evrard.yml")
    assert evrard["Gravity"] == {"enabled": True, "G": 1.0, "softening": 0.001}
    assert evrard["SPH"]["h_max"] == 0.5
    assert read_particles(tmp_path / "ics" / "evrard.hdf5").n == 216


def test_glass_params(tmp_path) -> None:
    grid = tmp_path / "grid.hdf5"
    assert _run("grid", "--n", "8", "--out-ic", grid) == 0
    faithful = tmp_path / "faithful.yml"
    fast = tmp_path / "fast.yml"
    assert _run("glass-params", "--grid", grid, "--mode", "faithful", "--scheme", "du",
                "--kernel", "cubic-spline", "--out-params", faithful) == 0
    assert _run("glass-params", "--grid", grid, "--mode", "fast", "--scheme", "pu",
                "--kernel", "wendland-c2", "--out-params", fast) == 0
    f = _load(faithful)
    assert f["TimeIntegration"]["time_end"] == 100.0
    assert f["TimeIntegration"]["dt_max"] == 0.01
    assert f["TimeIntegration"]["timestep_limiter"] is False
    assert f["InitialConditions"] == {"file_name": "grid.hdf5", "periodic": True}
    assert f["Relaxation"]["damping_time"] == 0.0
    assert 0 < f["Statistics"]["delta_time"] <= 1.0
    assert f["Scheme"] == {"name": "du", "kernel": "cubic-spline"}
    assert f["Gravity"]["enabled"] is False
    q = _load(fast)
    assert q["Relaxation"]["damping_time"] > 0
    assert q["TimeIntegration"]["time_end"] <= 0.1 * f["TimeIntegration"]["time_end"]
    assert q["Statistics"]["delta_time"] < q["TimeIntegration"]["time_end"]
    # Damping schedule: long tau_1, then a short quench over the end of the run.
    relax = q["Relaxation"]
    assert 0 < relax["quench_damping_time"] < relax["damping_time"]
    assert 0 < relax["quench_start_time"] < q["TimeIntegration"]["time_end"]
    t_x = crossing_time(read_particles(grid))
    assert q["TimeIntegration"]["time_end"] - relax["quench_start_time"] == pytest.approx(
        glass.FAST_QUENCH_CROSSINGS * t_x)
    assert relax["quench_damping_time"] == pytest.approx(glass.FAST_QUENCH_DAMPING_CROSSINGS * t_x)
    assert relax["damping_time"] == pytest.approx(glass.FAST_DAMPING_CROSSINGS * t_x)
    # Overrides; a zero quench damping time writes the single-stage (constant tau) relaxation.
    plain = tmp_path / "plain.yml"
    assert _run("glass-params", "--grid", grid, "--mode", "fast", "--damping-crossings", "5",
                "--end-crossings", "40", "--quench-damping-crossings", "0",
                "--out-params", plain) == 0
    p = _load(plain)
    assert p["Relaxation"] == {"damping_time": pytest.approx(5 * t_x)}
    assert p["TimeIntegration"]["time_end"] == pytest.approx(40 * t_x)
    assert _run("glass-params", "--grid", grid, "--mode", "fast", "--quench-crossings", "-1",
                "--out-params", plain) == 1
    # `grid --out-params` writes the faithful relaxation.
    assert _run("grid", "--n", "8", "--out-ic", grid, "--out-params", tmp_path / "g.yml") == 0
    assert _load(tmp_path / "g.yml")["TimeIntegration"]["time_end"] == 100.0


def test_yaml_scalars() -> None:
    text = to_yaml({"A": {"a": 1e-9, "b": 1e16, "c": 3.0, "d": "x: y", "e": [1e-3, 2.0], "f": True}})
    data = yaml.safe_load(text)["A"]
    assert data == {"a": 1e-9, "b": 1e16, "c": 3.0, "d": "x: y", "e": [1e-3, 2.0], "f": True}
    assert isinstance(data["a"], float) and isinstance(data["b"], float)


def _listing(directory) -> list[str]:
    return sorted(os.listdir(directory))


def test_atomic_ic_write_leaves_nothing(tmp_path, monkeypatch) -> None:
    def broken(group, ps):
        group.create_dataset("Coordinates", data=ps.pos)
        raise RuntimeError("disk full")

    monkeypatch.setattr(hdf5_ic, "_write_datasets", broken)
    with pytest.raises(RuntimeError):
        write_ic(tmp_path / "a.hdf5", make_grid(4))
    assert _listing(tmp_path) == []


def test_atomic_overwrite_keeps_old_file(tmp_path, monkeypatch) -> None:
    target = tmp_path / "a.yml"
    write_text(target, "old\n")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            with open(tmp, "w", encoding="utf-8") as handle:
                handle.write("partial")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old\n"
    assert _listing(tmp_path) == ["a.yml"]


def test_failed_product_writes_nothing(tmp_path, glass8, capsys) -> None:
    out = tmp_path / "out"
    assert _run("sedov", "--glass", glass8, "--n", "16", "--out-ic", out / "s.hdf5",
                "--out-params", out / "s.yml") == 1
    assert not out.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.match(r"ics( [a-z-]+)?: error:", err)


def test_invalid_values_rejected(tmp_path) -> None:
    with pytest.raises(ICError):
        write_ic(tmp_path / "x.hdf5", hdf5_ic.ParticleSet(
            box=np.ones(3), pos=np.full((1, 3), 1.5), vel=np.zeros((1, 3)), mass=np.ones(1),
            h=np.ones(1), u=np.ones(1), ids=np.ones(1, dtype=np.uint64)))
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("args, named", [
    (["grid"], "--n"),
    (["grid", "--n", "0", "--out-ic", "x.hdf5"], "argument --n:"),
    (["grid", "--n", "4", "--jitter", "0.7", "--out-ic", "x.hdf5"], "jitter"),
    (["sedov", "--glass", "missing.hdf5", "--n", "4", "--out-ic", "a.hdf5", "--out-params", "a.yml"],
     "missing.hdf5"),
    (["sedov", "--glass", "g.hdf5", "--n", "4", "--t-end", "-1", "--out-ic", "a.hdf5",
      "--out-params", "a.yml"], "argument --t-end:"),
    (["sod", "--glass-high", "a", "--glass-low", "b", "--n", "4", "--t-end", "nan", "--out-ic", "a.hdf5",
      "--out-params", "a.yml"], "argument --t-end:"),
    (["noh", "--n", "4", "--jitter", "-0.1", "--out-ic", "a.hdf5", "--out-params", "a.yml"],
     "argument --jitter:"),
    (["evrard", "--n", "4", "--scheme", "sph", "--out-ic", "a.hdf5", "--out-params", "a.yml"],
     "argument --scheme:"),
    (["glass-params", "--grid", "missing.hdf5", "--mode", "slow", "--out-params", "a.yml"],
     "argument --mode:"),
    (["bogus"], "invalid choice"),
])
def test_cli_bad_arguments(tmp_path, args, named) -> None:
    """Exit status 1, one line on stderr naming the argument (or file), and nothing written."""
    env = dict(os.environ, PYTHONPATH=REPO)
    proc = subprocess.run([sys.executable, "-m", "ics", *args], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and re.match(r"ics( [a-z-]+)?: error:", proc.stderr)
    assert named in proc.stderr, proc.stderr
    assert _listing(tmp_path) == []


def test_cli_quality_json(tmp_path) -> None:
    import json
    grid = tmp_path / "g.hdf5"
    write_ic(grid, make_grid(6))
    env = dict(os.environ, PYTHONPATH=REPO)
    proc = subprocess.run([sys.executable, "-m", "ics", "glass-quality", "--glass", str(grid),
                           "--kernel", "quintic-spline"], cwd=REPO, env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["num_particles"] == 216 and data["density_rel_scatter"] < 1e-3
