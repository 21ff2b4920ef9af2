"""Sub-commands: score writes a complete record; each plot writes non-empty PNG and PDF."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.__main__ import main
from analysis.tests import synthetic

RECORD_KEYS = {"test", "scheme", "kernel", "n", "l1", "wall_seconds", "steps",
               "particle_updates", "time"}


def _summary(path, scheme="pu"):
    path.write_text(json.dumps({
        "status": "ok", "reason": "", "scheme": scheme, "kernel": "wendland-c2",
        "num_particles": 4000, "threads": 2, "wall_seconds": 3.5, "steps": 120,
        "particle_updates": 48000, "time_end": 0.05, "snapshots": ["x_0000.hdf5"],
    }))
    return path


def test_score_writes_complete_record(tmp_path):
    snap = synthetic.write(tmp_path / "sedov.hdf5", synthetic.sedov_fields(n=4096), scheme="anarchy-pu")
    out = tmp_path / "sub" / "record.json"
    rc = main(["score", "--test", "sedov", "--snapshot", str(snap), "--summary",
               str(_summary(tmp_path / "run_summary.json")), "--out", str(out)])
    assert rc == 0
    rec = json.loads(out.read_text())
    assert RECORD_KEYS <= set(rec)
    assert rec["scheme"] == "anarchy-pu"  # from /HydroScheme, not the summary
    assert rec["kernel"] == "wendland-c2"
    assert rec["n"] == 16
    assert rec["wall_seconds"] == 3.5 and rec["steps"] == 120 and rec["particle_updates"] == 48000
    assert rec["time"] == 0.05
    assert set(rec["l1"]) == {"shell"} and rec["l1"]["shell"] < 1e-9
    assert not list(tmp_path.glob("sub/.*"))  # no temporary left behind


def test_score_sod_and_evrard(tmp_path, evrard_reference_file):
    summary = str(_summary(tmp_path / "run_summary.json"))
    snap = synthetic.write(tmp_path / "sod.hdf5", synthetic.sod_fields(n=18 * 8**3, perturbation=0.02))
    assert main(["score", "--test", "sod", "--snapshot", str(snap), "--summary", summary,
                 "--out", str(tmp_path / "sod.json")]) == 0
    rec = json.loads((tmp_path / "sod.json").read_text())
    assert rec["n"] == 8 and set(rec["l1"]) == {"rarefaction", "contact", "shock", "tube"}
    assert all(v > 0 for v in rec["l1"].values())
    from analysis.exact.evrard import read_reference

    ref = read_reference(evrard_reference_file)
    snap = synthetic.write(tmp_path / "evrard.hdf5", synthetic.evrard_fields(ref, n=1000))
    out = tmp_path / "evrard.json"
    assert main(["score", "--test", "evrard", "--snapshot", str(snap), "--summary", summary,
                 "--out", str(out)]) == 1  # no reference given
    assert main(["score", "--test", "evrard", "--snapshot", str(snap), "--summary", summary,
                 "--reference", str(evrard_reference_file), "--n", "10", "--out", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["n"] == 10 and rec["options"]["reference_n_shells"] == "400"


def _assert_figures(prefix):
    for suffix in (".png", ".pdf"):
        path = prefix.parent / (prefix.name + suffix)
        assert path.exists() and path.stat().st_size > 1000, path


def test_plot_profile(tmp_path, evrard_reference_file):
    from analysis.exact.evrard import read_reference

    ref = read_reference(evrard_reference_file)
    builders = {
        "sedov": lambda p: synthetic.sedov_fields(n=3000, perturbation=p),
        "gresho": lambda p: synthetic.gresho_fields(n=3000, perturbation=p),
        "sod": lambda p: synthetic.sod_fields(n=3000, perturbation=p),
        "evrard": lambda p: synthetic.evrard_fields(ref, n=3000, perturbation=p),
    }
    for test, build in builders.items():
        snaps = [str(synthetic.write(tmp_path / f"{test}_{s}.hdf5", build(p), scheme=s))
                 for s, p in (("du", 0.05), ("pu", 0.02), ("anarchy-pu", 0.01))]
        prefix = tmp_path / f"profile_{test}"
        args = ["plot-profile", "--test", test, "--snapshots", *snaps, "--out", str(prefix)]
        if test == "evrard":
            args += ["--reference", str(evrard_reference_file)]
        assert main(args) == 0
        _assert_figures(prefix)


def test_plot_glass_energy(tmp_path):
    files = []
    for i in range(2):
        path = tmp_path / f"glass{i}" / "statistics.txt"
        path.parent.mkdir()
        t = np.linspace(0, 100, 201)
        ek = 1e-9 + 1e-3 * t * np.exp(-t / (5 + i))
        rows = [f"{j} {t[j]} 0.01 64 {ek[j]} 0.75 0 0.75 1 0 0 0" for j in range(t.size)]
        path.write_text("# step time dt active E_kin E_therm E_pot E_tot mass p_x p_y p_z\n"
                        + "\n".join(rows) + "\n")
        files.append(str(path))
    prefix = tmp_path / "glass"
    assert main(["plot-glass-energy", "--stats", *files, "--labels", "du", "gizmo-mfm",
                 "--out", str(prefix)]) == 0
    _assert_figures(prefix)


def _records(tmp_path):
    paths = []
    for k, scheme in enumerate(["du", "pu", "gizmo-mfm"]):
        for n in (8, 16, 32):
            rec = {"test": "sod", "scheme": scheme, "kernel": "wendland-c2", "n": n,
                   "l1": {r: 0.1 * (n / 8.0) ** (-0.5 - 0.1 * k) * (i + 1)
                          for i, r in enumerate(["rarefaction", "contact", "shock", "tube"])},
                   "wall_seconds": 0.01 * n**3 * (1 + k), "steps": 10, "particle_updates": 100,
                   "time": 0.2, "num_particles": 18 * n**3}
            path = tmp_path / f"rec_{scheme}_{n}.json"
            path.write_text(json.dumps(rec))
            paths.append(str(path))
    return paths


def test_plot_convergence_from_records_and_csv(tmp_path):
    paths = _records(tmp_path)
    prefix = tmp_path / "conv"
    assert main(["plot-convergence", "--scores", *paths, "--out", str(prefix)]) == 0
    _assert_figures(prefix)
    csv_path = tmp_path / "scores.csv"
    assert main(["collect-scores", "--records", *paths, "--out", str(csv_path)]) == 0
    assert len(csv_path.read_text().splitlines()) == 1 + 9  # one row per run
    prefix2 = tmp_path / "conv_csv"
    assert main(["plot-convergence", "--scores", str(csv_path), "--region", "shock",
                 "--out", str(prefix2)]) == 0
    _assert_figures(prefix2)


def test_fit_slope():
    from analysis.report import loglog_fit

    x = np.array([1e3, 1e4, 1e5])
    slope, intercept = loglog_fit(x, 2.0 * x**-0.5)
    assert abs(slope + 0.5) < 1e-12 and abs(intercept - np.log10(2.0)) < 1e-12


ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("args, named", [
    (["score", "--test", "sedov", "--snapshot", "s.hdf5", "--out", "r.json", "--n", "-3"], "argument --n:"),
    (["score", "--test", "cubic", "--snapshot", "s.hdf5", "--out", "r.json"], "argument --test:"),
    (["evrard-reference", "--shells", "0", "--out", "e.txt"], "argument --shells:"),
    (["exact-values", "--time-sod", "-0.2"], "argument --time-sod:"),
    (["score", "--snapshot", "s.hdf5"], "required"),
    (["bogus"], "invalid choice"),
])
def test_usage_errors_exit_1_with_one_line(tmp_path, args, named):
    """As `ics` and the engine: a usage error is exit status 1 and one line naming the argument."""
    proc = subprocess.run([sys.executable, "-m", "analysis", *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=60, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("analysis"), proc.stderr
    assert named in proc.stderr
    assert list(tmp_path.iterdir()) == []  # nothing written
