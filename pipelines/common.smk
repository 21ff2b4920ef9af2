# Shared helpers of the study pipeline: the configuration, the list of runs, paths, the engine stamp.
#
# Everything here runs when Snakemake parses the workflow (also for `snakemake -n`). The only side
# effect is the engine version stamp (see `engine.refresh_stamp` below).

import os
import shlex
import sys
from pathlib import Path

import yaml

# The repository is on sys.path: Snakemake puts the Snakefile's directory there.
from pipelines import config_check
from toolbox import engine

# The repository (where the Snakefile lives); results/ and logs/ go to the working directory
# (the repository by default, or `snakemake --directory DIR`).
ROOT = Path(workflow.basedir).resolve()

TEST_NAMES = ("sedov", "gresho", "sod", "evrard")
BASE = "base"  # the variant wildcard of an unscanned run

DEFAULTS = {
    "study": "study",
    "schemes": "available",
    "kernels": ["wendland-c2"],
    "eta": 1.2348,
    "threads": 2,
    "tests": {},
    "glass": {"mode": "fast", "damping_crossings": None, "end_crossings": None,
              "jitter": 0.001, "seed": 0, "scheme": None},
    "evrard_reference": {"shells": 16000},
    "score": {"sod_variant": "exact", "gresho_radius": "cylindrical"},
    "report": {"title": "SPH Arena study", "muted": []},
    "engine": {"build": True, "binary": "build/bin/arena", "stamp": "sources"},
    "scheme_dir": "configs/schemes",
    "scan": [],
}


def _merge(base, over):
    """Recursive dict merge: values of ``over`` win; returns a new dict."""
    out = dict(base)
    for key, value in (over or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def as_bool(value):
    """A config flag: `--config` passes strings ("false", "no", "0" are false)."""
    if isinstance(value, str):
        return value.strip().lower() not in ("false", "no", "0", "off", "")
    return bool(value)


def _repo_path(path):
    """``path`` as given if absolute, else relative to the repository."""
    p = Path(str(path))
    return p if p.is_absolute() else ROOT / p


# Without --configfile the default study; `--config key=value` alone still starts from it.
if "tests" not in config:
    with open(ROOT / "configs" / "study.yaml", encoding="utf-8") as handle:
        _given = dict(config)
        config.clear()
        config.update(_merge(yaml.safe_load(handle), _given))


def refuse(error):
    """A bad config: its one line, exit 1. os._exit, because Snakemake frames any exception raised
    while it parses the workflow with the file, the line and a traceback (three lines or more)."""
    sys.stderr.write(f"{error}\n")
    sys.stderr.flush()
    os._exit(1)


# `--config` values, typed as YAML (Snakemake leaves nested ones as strings), over the config file.
config.update(_merge(config, config_check.typed(workflow.overwrite_config)))
try:
    config_check.validate_schema(config)
except config_check.ConfigError as _err:
    refuse(_err)
CFG = _merge(DEFAULTS, config)

STUDY = str(CFG["study"])
R = f"results/{STUDY}"            # every output of this study
LOGS = f"logs/{STUDY}"
BENCH = f"{R}/benchmarks"
ARENA = str(_repo_path(CFG["engine"]["binary"]))
SCHEME_DIR = _repo_path(CFG["scheme_dir"])
ENGINE_STAMP = f"{R}/engine.version"   # per study: studies may run different binaries
THREADS = int(CFG["threads"])
# Every rule's shell runs Debian's python3 (/usr/bin first on PATH: another python3 on the PATH may
# lack the packages) with the repository on PYTHONPATH, so `python3 -m ics`, `-m analysis` and
# `-m pipelines.tools` work from any working directory.
shell.prefix(f"set -euo pipefail; export PATH=/usr/bin:$PATH PYTHONPATH={shlex.quote(str(ROOT))}; ")
CONFIG_FILES = [str(Path(f).resolve()) for f in (workflow.overwrite_configfiles or [])] or [
    str(ROOT / "configs" / "study.yaml")]

wildcard_constraints:
    test="|".join(TEST_NAMES),
    scheme="[a-z0-9-]+",
    kernel="[a-z0-9-]+",
    n="[0-9]+",
    variant="[^/]+",


def available_schemes():
    """Schemes of `arena list` (in its order), else the scheme files in SCHEME_DIR."""
    try:
        return list(engine.listing("schemes", ARENA))
    except engine.EngineError:
        return sorted(p.stem for p in SCHEME_DIR.glob("*.yaml"))


def _engine_kernels():
    """Kernels of `arena list`; None without a working binary (then not checked)."""
    try:
        return engine.listing("kernels", ARENA)
    except engine.EngineError:
        return None


def _scheme_list(value):
    return available_schemes() if value in (None, "available", "all") else [str(s) for s in value]


try:
    config_check.check_names(CFG, available_schemes(), _engine_kernels())
except config_check.ConfigError as _err:
    refuse(_err)


# ---------------------------------------------------------------------------------------------
# The engine stamp (toolbox/engine.py).
#
# Rules depend on results/<study>/engine.version, never on the binary (which would rerun everything on
# every rebuild). The stamp holds the SHA-256 of the engine sources' content (engine.stamp: sources;
# with engine.stamp: hash, also the binary's SHA-256). It is rewritten only when that text changes,
# so its mtime moves only when the engine does: a commit of the README or of the Python side reruns
# nothing, an uncommitted edit of an engine source reruns every engine run. It is refreshed here,
# when the workflow is parsed (also for `snakemake -n`), so the runs of the invocation that rebuilds
# the engine are already planned against the new sources. With engine.stamp: hash and no binary
# yet, the `engine_version` rule writes it after the build.
# ---------------------------------------------------------------------------------------------
STAMP_MODE = str(CFG["engine"].get("stamp", "sources"))


def engine_stamp_text():
    """The stamp text of the current sources (and binary); None if the binary is needed but missing."""
    if STAMP_MODE == "hash" and not Path(ARENA).exists():
        return None
    return engine.stamp_text(ARENA, STAMP_MODE, ROOT)


ENGINE_TEXT = engine_stamp_text()
if ENGINE_TEXT is not None:
    engine.refresh_stamp(ENGINE_STAMP, ARENA, STAMP_MODE, ROOT)


SCHEMES = _scheme_list(CFG["schemes"])
KERNELS = [str(k) for k in CFG["kernels"]]
TESTS = {t: spec for t, spec in (CFG["tests"] or {}).items() if spec}


def fiducial(test):
    """Fiducial resolution label of ``test`` (config `fiducial`, else its largest n)."""
    spec = TESTS[test]
    return int(spec.get("fiducial") or max(spec["n"]))


# ---------------------------------------------------------------------------------------------
# Runs: (test, scheme, kernel, n, variant). Base runs from `tests`, scan runs from `scan`.
# ---------------------------------------------------------------------------------------------
def _fmt_value(value):
    """Readable, round-trippable text of a scanned value (YAML scalar)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _scans():
    scans = CFG.get("scan") or []
    return [scans] if isinstance(scans, dict) else list(scans)


SCANS = []
for _s in _scans():
    SCANS.append({
        "parameter": str(_s["parameter"]),
        "values": [_fmt_value(v) for v in _s["values"]],
        "tests": [str(t) for t in (_s.get("tests") or list(TESTS))],
        "schemes": _scheme_list(_s.get("schemes")),
        "kernels": [str(k) for k in (_s.get("kernels") or KERNELS)],
        "n": [int(x) for x in (_s.get("n") or [])],
    })


def variant_name(parameter, value):
    """The variant wildcard (and label suffix) of a scanned run: 'Section.key=value'."""
    return f"{parameter}={value}"


RUNS = []  # dicts: test, scheme, kernel, n, variant
for _t, _spec in TESTS.items():
    for _scheme in SCHEMES:
        for _kernel in KERNELS:
            for _n in _spec["n"]:
                RUNS.append(dict(test=_t, scheme=_scheme, kernel=_kernel, n=int(_n), variant=BASE))
for _s in SCANS:
    for _t in _s["tests"]:
        for _scheme in _s["schemes"]:
            for _kernel in _s["kernels"]:
                for _n in (_s["n"] or [fiducial(_t)]):
                    for _v in _s["values"]:
                        RUNS.append(dict(test=_t, scheme=_scheme, kernel=_kernel, n=int(_n),
                                         variant=variant_name(_s["parameter"], _v)))


def run_label(r):
    """Readable run label, e.g. 'sedov/pu/wendland-c2/n16' or '.../SPH.resolution_eta=1.3'."""
    base = f"{r['test']}/{r['scheme']}/{r['kernel']}/n{r['n']}"
    return base if r["variant"] == BASE else f"{base}/{r['variant']}"


def glass_sizes(test, n):
    """Glass sizes an IC of ``test`` at label ``n`` needs (Sod: 2n and n; Evrard: none)."""
    if test == "evrard":
        return []
    if test == "sod":
        return [2 * int(n), int(n)]
    return [int(n)]


def glass_scheme(scheme):
    """The scheme whose relaxation makes the glass of ``scheme``'s ICs: its own (glass.scheme
    null, as the paper does) or the one named by glass.scheme, shared by every scheme."""
    return CFG["glass"].get("scheme") or scheme


GLASSES = sorted({(glass_scheme(r["scheme"]), r["kernel"], g) for r in RUNS for g in glass_sizes(r["test"], r["n"])},
                 key=lambda x: (SCHEMES.index(x[0]) if x[0] in SCHEMES else 99, x[1], x[2]))
GRID_SIZES = sorted({g for _, _, g in GLASSES})


# ---------------------------------------------------------------------------------------------
# Paths (one place; the rules use these).
# ---------------------------------------------------------------------------------------------
def grid_file(n):
    return f"{R}/grid/grid_{n}.hdf5"


def glass_dir(scheme, kernel, n):
    return f"{R}/glass/{scheme}/{kernel}/n{n}"


def glass_file(scheme, kernel, n):
    return f"{R}/glass/{scheme}/{kernel}/glass_{n}.hdf5"


def ic_dir(test, scheme, kernel, n):
    return f"{R}/ics/{test}/{scheme}/{kernel}/n{n}"


def run_dir(test, scheme, kernel, n, variant):
    return f"{R}/runs/{test}/{scheme}/{kernel}/n{n}/{variant}"


def score_file(test, scheme, kernel, n, variant):
    return f"{R}/scores/{test}/{scheme}/{kernel}/n{n}/{variant}.json"


def evrard_reference_file():
    return f"results/reference/evrard_{int(CFG['evrard_reference']['shells'])}.txt"


def scheme_file(scheme):
    """The fixed-parameter file of ``scheme`` (may not exist: then no fixed parameters)."""
    return str(SCHEME_DIR / f"{scheme}.yaml")


def scheme_inputs(wildcards):
    """Rule input: the scheme's parameter file if it exists."""
    path = scheme_file(wildcards.scheme)
    return [path] if Path(path).exists() else []


def _flatten(prefix, node, out):
    for key, value in node.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            _flatten(name, value, out)
        else:
            out.append((name, value))


def scheme_sets(scheme):
    """`--set Section.key=value ...` for the fixed parameters of ``scheme``."""
    path = Path(scheme_file(scheme))
    if not path.exists():
        return ""
    pairs = []
    _flatten("", yaml.safe_load(path.read_text(encoding="utf-8")) or {}, pairs)
    return " ".join(f"--set '{k}={_fmt_value(v)}'" for k, v in pairs)


def engine_inputs():
    """What every engine run takes as input: the stamp, and the binary (ancient: order only)."""
    return {"stamp": ENGINE_STAMP, "binary": ancient(ARENA)}


def all_targets():
    """The targets of `all`: the report, the scores CSV (if the study has runs), and the
    stress matrix (only when the config has a non-empty `stress:` section; pipelines/stress.smk)."""
    out = [f"{R}/report/index.html", f"{R}/report/report.pdf"]
    if RUNS:
        out.append(f"{R}/scores.csv")
    return out + stress_targets()


# ---------------------------------------------------------------------------------------------
# Inputs and parameters of the stages' rules (kept here: the stage files hold rules only).
# ---------------------------------------------------------------------------------------------

# -- build (pipelines/build.smk)

ENGINE_SOURCES = [str(p) for p in engine.engine_sources(ROOT)]  # the files the stamp hashes


def engine_outdated():
    """Whether the binary is missing or its build record (<binary>.sources, written by
    scripts/build.sh and the build rule) names other sources than the current ones, by content."""
    return not engine.built_from_sources(ARENA, ROOT)


# -- glass (pipelines/glass.smk)

def _glass_mode_args():
    g = CFG["glass"]
    args = [f"--mode {g['mode']}"]
    if g["mode"] == "fast":
        if g.get("damping_crossings") is not None:
            args.append(f"--damping-crossings {g['damping_crossings']}")
        if g.get("end_crossings") is not None:
            args.append(f"--end-crossings {g['end_crossings']}")
    return " ".join(args)


# -- ics (pipelines/ics.smk)

def ic_glass_inputs(w):
    """Glass inputs of an IC: {glass} (Sedov, Gresho), {high, low} (Sod), none (Evrard)."""
    if w.test == "sod":
        return {"high": glass_file(glass_scheme(w.scheme), w.kernel, 2 * int(w.n)),
                "low": glass_file(glass_scheme(w.scheme), w.kernel, int(w.n))}
    if w.test == "evrard":
        return {}
    return {"glass": glass_file(glass_scheme(w.scheme), w.kernel, int(w.n))}


def ic_command(w, input):
    """The ics sub-command line (without the common options) of this test."""
    if w.test == "sod":
        return f"sod --glass-high {input.high} --glass-low {input.low} --n {w.n}"
    if w.test == "evrard":
        return f"evrard --n {w.n}"
    return f"{w.test} --glass {input.glass} --n {w.n}"


# -- run (pipelines/run.smk)

def run_sets(w):
    """`--set` options of a run: the scheme's fixed parameters, then the scanned parameter."""
    sets = scheme_sets(w.scheme)
    if w.variant != BASE:
        sets += f" --set '{w.variant}'"
    return sets


# -- score (pipelines/score.smk)

def score_inputs(w):
    out = {"summary": f"{R}/runs/{w.test}/{w.scheme}/{w.kernel}/n{w.n}/{w.variant}/run_summary.json"}
    if w.test == "evrard":
        out["reference"] = evrard_reference_file()
    return out


def score_label(w):
    return run_label(dict(test=w.test, scheme=w.scheme, kernel=w.kernel, n=w.n, variant=w.variant))


# -- report (pipelines/report.smk)

FIG = f"{R}/figures"


def base_runs(test, kernel=None, n=None):
    return [r for r in RUNS if r["test"] == test and r["variant"] == BASE
            and (kernel is None or r["kernel"] == kernel) and (n is None or r["n"] == n)]


def fiducial_runs(test, kernel):
    """Base runs at the fiducial label (or the largest label run, if the fiducial is not run)."""
    runs = base_runs(test, kernel)
    labels = {r["n"] for r in runs}
    n = fiducial(test) if fiducial(test) in labels else max(labels)
    return [r for r in runs if r["n"] == n]


def profile_inputs(w):
    out = {"summaries": [f"{run_dir(r['test'], r['scheme'], r['kernel'], r['n'], BASE)}/run_summary.json"
                         for r in fiducial_runs(w.test, w.kernel)]}
    if w.test == "evrard":
        out["reference"] = evrard_reference_file()
    return out


def glass_figure_inputs(w):
    return [f"{glass_dir(s, k, g)}/statistics.txt" for s, k, g in GLASSES
            if k == w.kernel and g == int(w.n)]


TEST_KERNELS = sorted({(r["test"], r["kernel"]) for r in RUNS if r["variant"] == BASE},
                      key=lambda x: (TEST_NAMES.index(x[0]), x[1]))


GLASS_FIGURES = sorted({(k, g) for _, k, g in GLASSES})


def report_figures():
    out = []
    for t, k in TEST_KERNELS:
        out += [f"{FIG}/profile_{t}_{k}.png", f"{FIG}/convergence_{t}_{k}.png"]
    out += [f"{FIG}/glass_energy_{k}_n{g}.png" for k, g in GLASS_FIGURES]
    return out
