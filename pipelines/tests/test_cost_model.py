"""The cost model (pipelines/cost_model.py), the plan command (scripts/plan.sh) and the rules'
resources (pipelines/resources.smk), against the committed calibration."""
from __future__ import annotations

import json
import math
import re
import shutil
import statistics
import subprocess
from pathlib import Path

import pytest

from pipelines.cost_model import CALIBRATION, CostModel, step_floor
from pipelines.cost_plan import StudyPlan, _load_config, threads_for

ROOT = Path(__file__).resolve().parents[2]

CALIB = json.loads(CALIBRATION.read_text())
MODEL = CostModel(CALIB)


def _plan_json(*args: str) -> dict:
    out = subprocess.run(["bash", str(ROOT / "scripts" / "plan.sh"), "--json", *args],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout)


def _calibrated(test: str, scheme: str, kernel: str = "wendland-c2", n: int | None = None) -> dict:
    pts = [r for r in CALIB["runs"] if r["test"] == test and r["scheme"] == scheme
           and r["kernel"] == kernel and (n is None or r["n"] == n)]
    assert pts, f"the calibration has no {test} {scheme} {kernel} {n}"
    return max(pts, key=lambda r: r["n"])


def _hand_run(test: str, scheme: str, n: int) -> tuple[float, int]:
    """Core-seconds and steps of a Wendland C2 run beyond every known N of (test, scheme), by hand
    from the calibration records (the rules of pipelines/cost_model.py's docstring)."""
    runs = [r for r in CALIB["runs"] if r["test"] == test and r["scheme"] == scheme
            and r["kernel"] == "wendland-c2"]
    ref = min(runs, key=lambda r: (abs(math.log(n / r["n"])), -r["n"]))      # nearest N, larger first
    known = {c["n"]: c["steps"] for c in CALIB.get("step_counts", [])
             if (c["test"], c["scheme"], c["kernel"]) == (test, scheme, "wendland-c2")}
    known.update({r["n"]: r["steps"] for r in runs})
    assert n > max(known), "the hand check covers extrapolation only"
    pairs = sorted(known.items())
    own = [math.log(b / a) / math.log(m / k) for (k, a), (m, b) in zip(pairs, pairs[1:])]
    alpha = max(statistics.median(own), 1.0) if own else 1.0
    t_end, dt_max = {"sedov": (0.05, 1e-2), "gresho": (1.0, 1e-2), "sod": (0.2, 1e-2),
                     "evrard": (0.8, 1e-3)}[test]
    n_known = max(known)
    steps = max(step_floor(t_end, dt_max), round(known[n_known] * (n / n_known) ** alpha))
    particles = MODEL.particles(test, n)
    floor = step_floor(t_end, dt_max)   # every particle is updated at least this often
    per_particle = min(steps, floor + max(ref["updates"] / ref["particles"] - floor, 0) * steps / ref["steps"])
    updates = particles * per_particle
    # The throughput trend from ref's N to the next larger calibrated N: this test's schemes, else all.
    trend = 1.0
    for tests in ([test], ["sedov", "gresho", "sod", "evrard"]):
        ratios = []
        for key in {(r["test"], r["scheme"], r["kernel"]) for r in CALIB["runs"] if r["test"] in tests}:
            by_n = {r["n"]: r for r in CALIB["runs"] if (r["test"], r["scheme"], r["kernel"]) == key}
            bigger = [m for m in by_n if m > ref["n"]]
            if ref["n"] in by_n and bigger:
                far, near = by_n[min(bigger, key=lambda m: abs(math.log(n / m)))], by_n[ref["n"]]
                ratios.append((far["updates"] / far["core_seconds"]) / (near["updates"] / near["core_seconds"]))
        if ratios:
            trend = statistics.median(ratios)
            break
    return updates / (ref["updates"] / ref["core_seconds"] * trend), steps


def test_a_calibrated_run_costs_what_it_measured() -> None:
    ref = _calibrated("sedov", "du", n=16)
    cost = MODEL.run("sedov", "du", "wendland-c2", 16)
    assert cost.steps == ref["steps"] and cost.particles == ref["particles"]
    assert cost.core_seconds == pytest.approx(ref["core_seconds"], rel=1e-12)


def test_an_extrapolated_run_by_hand() -> None:
    # Gresho GIZMO-MFM at N = 64: beyond every calibrated N, so steps ~ N^max(alpha, 1).
    core, steps = _hand_run("gresho", "gizmo-mfm", 64)
    cost = MODEL.run("gresho", "gizmo-mfm", "wendland-c2", 64)
    assert cost.steps == steps
    assert cost.particles == 64**3
    assert cost.core_seconds == pytest.approx(core, rel=1e-9)


def test_two_run_plan_totals_by_hand(tmp_path) -> None:
    # Two runs (Sedov DU at 16, Gresho MFM at 64) on one shared fast glass each: the plan's totals
    # are the two runs, the two glasses and the Python jobs, each priced by hand or by the model.
    cfg = tmp_path / "two.yaml"
    cfg.write_text("study: two\nschemes: [du]\nkernels: [wendland-c2]\nthreads: 2\n"
                   "tests:\n  sedov: {n: [16]}\n"
                   "glass: {mode: fast, scheme: pu}\nscan: []\n")
    out = _plan_json("--configfile", str(cfg), "--nodes", "1", "--cores-per-node", "2")["config"]
    sedov_core = _calibrated("sedov", "du", n=16)["core_seconds"]
    # threads x wall = 2 x core / (2 eff(2) speed)
    eff2 = (1.0 / (1.0 + CALIB["parallel"]["serial_fraction"])) * CALIB["parallel"].get("speed", 1.0)
    assert out["sedov"]["jobs"] == 1
    assert out["sedov"]["core_hours"] == pytest.approx(sedov_core / eff2 / 3600, rel=1e-9)
    assert out["sedov"]["wall_here_hours"] == pytest.approx(sedov_core / (2 * eff2) / 3600, rel=1e-9)
    glass = [g for g in CALIB["glasses"] if g["n"] == 16 and g["mode"] == "fast"][0]
    assert out["glass"]["core_hours"] == pytest.approx(glass["core_seconds"] / eff2 / 3600, rel=1e-9)
    py = out["python jobs"]
    assert py["jobs"] == 4  # grid, glass quality, IC, score
    total = out["sedov"]["core_hours"] + out["glass"]["core_hours"] + py["core_hours"]
    assert out["total"]["core_hours"] == pytest.approx(total, rel=1e-12)
    # One run after another on this machine: sedov needs the glass, the glass its grid.
    assert out["total"]["wall_here_hours"] >= out["sedov"]["wall_here_hours"] + out["glass"]["wall_here_hours"]

    cfg.write_text("study: two\nschemes: [gizmo-mfm]\nkernels: [wendland-c2]\nthreads: 2\n"
                   "tests:\n  gresho: {n: [64]}\nglass: {mode: fast, scheme: pu}\nscan: []\n")
    out = _plan_json("--configfile", str(cfg))["config"]
    core, _ = _hand_run("gresho", "gizmo-mfm", 64)
    assert out["gresho"]["core_hours"] == pytest.approx(core / eff2 / 3600, rel=1e-9)


@pytest.mark.parametrize("config, runs, glasses", [
    ("configs/study.yaml", 48, 3),                      # 6 schemes x 4 tests x 2 N; pu glasses 8, 16, 32
    ("configs/full.yaml", 6 * 3 * 3 * 4, 6 * 3 * 4),    # + one glass per scheme, kernel, size 16..128
])
def test_plan_of_the_shipped_configs(config, runs, glasses) -> None:
    out = _plan_json("--configfile", config, "--glass", "faithful")["faithful"]
    engine = ("sedov", "gresho", "sod", "evrard")
    assert sum(out[t]["jobs"] for t in engine) == runs
    assert out["glass"]["jobs"] == glasses
    stages = [s for s in out if s != "total"]
    assert out["total"]["core_hours"] == pytest.approx(sum(out[s]["core_hours"] for s in stages), rel=1e-12)
    assert out["total"]["jobs"] == sum(out[s]["jobs"] for s in stages)
    # The stage sums, by hand from the model's per-run predictions.
    cfg = _load_config([str(ROOT / config)])
    plan = StudyPlan(cfg, MODEL, glass_option="faithful")
    for t in engine:
        by_hand = sum(threads_for(cfg, j.particles) * j.wall(threads_for(cfg, j.particles), MODEL)
                      for j in plan.jobs if j.stage == t) / 3600
        assert out[t]["core_hours"] == pytest.approx(by_hand, rel=1e-12)
    # Here (2 cores, 2 threads a run) the engine runs go one at a time: wall >= their sum / 1.
    serial = sum(j.wall(2, MODEL) for j in plan.jobs if j.stage in engine) / 3600
    assert out["total"]["wall_here_hours"] >= serial
    # A cluster is faster than this machine and never faster than its cores allow.
    assert out["total"]["wall_cluster_hours"] < out["total"]["wall_here_hours"]
    assert out["total"]["wall_cluster_hours"] >= out["total"]["core_hours"] / (4 * 64) * 0.999


def test_full_study_tiled_glasses_cost_less() -> None:
    out = _plan_json("--configfile", "configs/full.yaml")
    assert set(out) == {"config", "faithful"}
    assert out["config"]["glass"]["core_hours"] < out["faithful"]["glass"]["core_hours"]
    for t in ("sedov", "gresho", "sod", "evrard"):
        assert out["config"][t] == out["faithful"][t]


def test_threads_grow_with_n() -> None:
    cfg = {"threads": 2, "threads_by_n": {16: 2, 64: 16, 128: 64}}
    assert threads_for(cfg, 8**3) == 2 and threads_for(cfg, 32**3) == 2
    assert threads_for(cfg, 100**3) == 16 and threads_for(cfg, 128**3) == 64
    assert threads_for({"threads": 1}, 128**3) == 1


def test_bad_input_is_one_line(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("tests: {sedov: {n: [64]}}\nglass: {tile: {sizes: [64], base: 48}}\n")
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "plan.sh"), "--configfile", str(bad)],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "glass.tile.sizes" in proc.stderr
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "plan.sh"), "--calibration",
                           str(tmp_path / "none.json")], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1 and "none.json" in proc.stderr and proc.stderr.count("\n") == 1


def _dry_run(config: str, cores: int) -> str:
    proc = subprocess.run(["snakemake", "-n", "--cores", str(cores), "--configfile", config,
                           "--config", "engine={build: true, binary: /tmp/sph-arena-cost-test/arena, stamp: version}",
                           "--directory", "/tmp/sph-arena-cost-test"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def _jobs(text: str, rule: str) -> list[dict]:
    """(wildcards, threads, resources) of each dry-run job of ``rule``."""
    out = []
    for block in text.split("\n\n"):
        if f"rule {rule}:" not in block:
            continue
        wild = re.search(r"wildcards: (.*)", block)
        threads = re.search(r"threads: (\d+)", block)
        res = re.search(r"resources: (.*)", block)
        out.append({"wildcards": wild.group(1) if wild else "", "threads": int(threads.group(1)) if threads else 1,
                    "resources": dict(kv.split("=", 1) for kv in res.group(1).split(", ")) if res else {}})
    return out


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")
def test_rules_get_their_resources_from_the_model() -> None:
    text = _dry_run("configs/study.yaml", 2)
    runs = _jobs(text, "run")
    assert len(runs) == 48 and len(_jobs(text, "glass")) == 3
    assert all(j["threads"] == 2 for j in runs)           # `threads: 2`, as before
    mfm = [j for j in runs if "scheme=gizmo-mfm" in j["wildcards"] and "test=gresho" in j["wildcards"]
           and "n=32" in j["wildcards"]][0]
    cost = MODEL.run("gresho", "gizmo-mfm", "wendland-c2", 32)
    assert int(mfm["resources"]["mem_mb"]) == MODEL.request_mem_mb(cost)
    assert int(mfm["resources"]["runtime"]) == MODEL.request_runtime_min(cost, 2)
    small = [j for j in runs if "test=sedov" in j["wildcards"] and "n=16" in j["wildcards"]][0]
    assert int(small["resources"]["runtime"]) < int(mfm["resources"]["runtime"])
    for rule in ("grid", "ic", "score", "glass_quality", "report"):
        assert all("mem_mb" in j["resources"] and "runtime" in j["resources"] for j in _jobs(text, rule))


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")
def test_full_study_on_a_big_node_gives_big_glasses_a_whole_node() -> None:
    text = _dry_run("configs/full.yaml", 64)
    glasses = _jobs(text, "glass") + _jobs(text, "glass_tile")
    big = [j for j in glasses if "n=128" in j["wildcards"]]
    small = [j for j in glasses if "n=16" in j["wildcards"]]
    assert big and small
    assert all(j["threads"] == 64 for j in big) and all(j["threads"] == 2 for j in small)
    assert len(_jobs(text, "run")) == 216
