# Stage "stress": the numerical-stability stress suite (issue 8). Active only when the config has
# a non-empty `stress:` section (configs/stress.yaml); the default study leaves it empty.
#
#   stress/<scene>.yaml  ->  ics <scene IC>  ->  arena run (wall limit)  ->  analysis stress-classify
#   ->  one record per (scene, scheme, kernel)  ->  analysis stress-matrix (CSV + figure)  ->  report
#
# Paths: results/<study>/stress/{grid,ics,runs,records}/..., matrix.csv, matrix.png.
# A run that fails (exit 2), crashes or hits the wall limit is a result (pipelines/tools.py run-engine);
# only exit 1 (bad input: an IC or pipeline bug) fails the rule.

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


if STRESS_RUNS:

    wildcard_constraints:
        scene="[a-z0-9-]+",

    rule stress_grid:
        output:
            stress_grid_file("{n}"),
        log:
            f"{LOGS}/stress/grid/grid_{{n}}.log",
        threads: 1
        resources:
            mem_mb=python_mem_mb(glass_particles),
            runtime=python_runtime(glass_particles),
        params:
            jitter=SCFG["jitter"],
            seed=SCFG["seed"],
        shell:
            "{PY} -m ics grid --n {wildcards.n} --jitter {params.jitter} --seed {params.seed} "
            "--out-ic {output} > {log} 2>&1"

    rule stress_ic:
        input:
            scene=lambda w: stress_scene_file(w.scene),
            grids=lambda w: [stress_grid_file(n) for n in stress_grids(w.scene)],
        output:
            ic=f"{SR}/ics/{{scene}}/{{scheme}}/{{kernel}}/ic.hdf5",
            params=f"{SR}/ics/{{scene}}/{{scheme}}/{{kernel}}/params.yml",
        log:
            f"{LOGS}/stress/ics/{{scene}}/{{scheme}}/{{kernel}}.log",
        threads: 1
        resources:
            mem_mb=python_mem_mb(stress_particles),
            runtime=python_runtime(stress_particles),
        params:
            command=stress_ic_command,
            eta=CFG["eta"],
        shell:
            "{PY} -m ics {params.command} --scheme {wildcards.scheme} --kernel {wildcards.kernel} "
            "--eta {params.eta} --out-ic {output.ic} --out-params {output.params} > {log} 2>&1"

    rule stress_run:
        input:
            unpack(lambda w: engine_inputs()),
            params=f"{SR}/ics/{{scene}}/{{scheme}}/{{kernel}}/params.yml",
            ic=f"{SR}/ics/{{scene}}/{{scheme}}/{{kernel}}/ic.hdf5",
            scene=lambda w: stress_scene_file(w.scene),
            scheme=scheme_inputs,
        output:
            summary=f"{SR}/runs/{{scene}}/{{scheme}}/{{kernel}}/run_summary.json",
        log:
            f"{LOGS}/stress/runs/{{scene}}/{{scheme}}/{{kernel}}.log",
        benchmark:
            f"{BENCH}/stress/runs/{{scene}}/{{scheme}}/{{kernel}}.tsv"
        threads: STRESS_THREADS
        resources:  # the run is killed at the scene's timeout (pipelines/stress_tools.py)
            mem_mb=lambda w: engine_mem_for(w.scheme, stress_particles(w)),
            runtime=lambda w: int(SCFG["timeout"]) // 60 + RUNTIME_SLACK_MIN,
        params:
            sets=stress_sets,
            rundir=lambda w: stress_run_dir(w.scene, w.scheme, w.kernel),
            timeout=SCFG["timeout"],
            nice=f"--nice {SCFG['nice']}" if SCFG.get("nice") is not None else "",
        shell:
            "{TOOLS} run-engine --arena {input.binary} --params {input.params} "
            "--threads {threads} --timeout {params.timeout} {params.nice} --out-dir {params.rundir} "
            "{params.sets} > {log} 2>&1"

    rule stress_classify:
        input:
            summary=f"{SR}/runs/{{scene}}/{{scheme}}/{{kernel}}/run_summary.json",
            scene=lambda w: stress_scene_file(w.scene),
        output:
            stress_record_file("{scene}", "{scheme}", "{kernel}"),
        log:
            f"{LOGS}/stress/records/{{scene}}/{{scheme}}/{{kernel}}.log",
        threads: 1
        resources:
            mem_mb=python_mem_mb(stress_particles),
            runtime=python_runtime(stress_particles),
        shell:
            "{PY} -m analysis stress-classify --scene {input.scene} --summary {input.summary} "
            "--scheme {wildcards.scheme} --kernel {wildcards.kernel} --out {output} > {log} 2>&1"

    rule stress_matrix:
        input:
            stress_records(),
        output:
            csv=f"{SR}/matrix.csv",
            png=f"{SR}/matrix.png",
        log:
            f"{LOGS}/stress/matrix.log",
        threads: 1
        resources:
            mem_mb=python_mem_mb(lambda w: len(STRESS_RUNS)),
            runtime=python_runtime(lambda w: len(STRESS_RUNS)),
        params:
            prefix=f"{SR}/matrix",
        shell:
            "{PY} -m analysis stress-matrix --records {input} --out {params.prefix} > {log} 2>&1"
