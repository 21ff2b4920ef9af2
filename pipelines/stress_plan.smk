# Planning of the stress suite (pipelines/stress.smk holds its rules): the config's `stress:`
# section, the scenes, the runs and their paths.

import re

STRESS_DEFAULTS = {"scenes": [], "schemes": None, "kernels": None, "kernels_by_scheme": {},
                   "scene_dir": "stress", "jitter": 0.05, "seed": 0, "timeout": 900, "nice": 10,
                   "threads": None}
SCFG = _merge(STRESS_DEFAULTS, CFG.get("stress") or {})
STRESS_SCENES = [str(s) for s in (SCFG["scenes"] or [])]
STRESS_SCHEMES = _scheme_list(SCFG["schemes"]) if SCFG["schemes"] is not None else SCHEMES
STRESS_KERNELS = [str(k) for k in (SCFG["kernels"] or KERNELS)]
STRESS_THREADS = int(SCFG["threads"] or THREADS)
STRESS_DIR = _repo_path(SCFG["scene_dir"])
SR = f"{R}/stress"


def stress_scene_file(scene):
    return str(STRESS_DIR / f"{scene}.yaml")


def _load_stress_scene(scene):
    path = Path(stress_scene_file(scene))
    if not path.exists():
        raise ValueError(f"stress scene {scene!r}: no file {path}")
    spec = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    if "ic" not in spec:
        raise ValueError(f"{path}: no `ic:` command")
    return spec


STRESS_SPECS = {s: _load_stress_scene(s) for s in STRESS_SCENES}
# `kernels_by_scheme: {gizmo-mfm: [wendland-c2]}` narrows the kernels of a scheme (the GIZMO
# schemes cost ~10x an SPH run on these scenes).
_BY_SCHEME = {str(k): [str(x) for x in v] for k, v in (SCFG["kernels_by_scheme"] or {}).items()}
STRESS_RUNS = [dict(scene=s, scheme=sc, kernel=k)
               for s in STRESS_SCENES for sc in STRESS_SCHEMES for k in _BY_SCHEME.get(sc, STRESS_KERNELS)]


def stress_grids(scene):
    """Lattice sizes N of the `{gridN}` placeholders in the scene's IC command."""
    return sorted({int(n) for n in re.findall(r"\{grid(\d+)\}", STRESS_SPECS[scene]["ic"])})


def stress_grid_file(n):
    return f"{SR}/grid/grid_{n}.hdf5"


def stress_run_dir(scene, scheme, kernel):
    return f"{SR}/runs/{scene}/{scheme}/{kernel}"


def stress_record_file(scene, scheme, kernel):
    return f"{SR}/records/{scene}/{scheme}/{kernel}.json"


def stress_records():
    return [stress_record_file(r["scene"], r["scheme"], r["kernel"]) for r in STRESS_RUNS]


def stress_known_files():
    """[<scene_dir>/known.yaml] when the suite runs and the file exists: the measured
    explanations of failing cells (analysis/stress_known.py), read by the matrix and the report."""
    path = STRESS_DIR / "known.yaml"
    return [str(path)] if STRESS_RUNS and path.exists() else []


def stress_targets():
    """What `rule all` needs from this stage (nothing when the suite is off)."""
    return [f"{SR}/matrix.csv", f"{SR}/matrix.png"] if STRESS_RUNS else []


def stress_particles(w):
    """Particles of a stress scene: its lattices' (the IC tools build on them), at least 64^3."""
    return sum(n**3 for n in stress_grids(w.scene)) or 64**3


def stress_ic_command(w):
    command = STRESS_SPECS[w.scene]["ic"]
    for n in stress_grids(w.scene):
        command = command.replace(f"{{grid{n}}}", stress_grid_file(n))
    return command


def stress_sets(w):
    sets = scheme_sets(w.scheme)
    for key, value in (STRESS_SPECS[w.scene].get("sets") or {}).items():
        sets += f" --set '{key}={_fmt_value(value)}'"
    return sets
