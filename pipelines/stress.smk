# Stage "stress": the numerical-stability stress suite (issue 8). Active only when the config has
# a non-empty `stress:` section (configs/stress.yaml); the default study leaves it empty.
#
#   stress/<scene>.yaml  ->  ics <scene IC>  ->  arena run (wall limit)  ->  analysis stress-classify
#   ->  one record per (scene, scheme, kernel)  ->  analysis stress-matrix (CSV + figure)  ->  report
#
# Paths: results/<study>/stress/{grid,ics,runs,records}/..., matrix.csv, matrix.png.
# A run that fails (exit 2), crashes or hits the wall limit is a result (pipelines/tools.py run-engine);
# only exit 1 (bad input: an IC or pipeline bug) fails the rule.

include: "stress_plan.smk"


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
            "python3 -m ics grid --n {wildcards.n} --jitter {params.jitter} --seed {params.seed} "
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
            "python3 -m ics {params.command} --scheme {wildcards.scheme} --kernel {wildcards.kernel} "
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
            "python3 -m pipelines.tools run-engine --arena {input.binary} --params {input.params} "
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
            "python3 -m analysis stress-classify --scene {input.scene} --summary {input.summary} "
            "--scheme {wildcards.scheme} --kernel {wildcards.kernel} --out {output} > {log} 2>&1"

    rule stress_matrix:
        input:
            records=stress_records(),
            known=stress_known_files(),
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
            prefix=lambda w, output: os.path.splitext(output.csv)[0],
            known=lambda w, input: f"--known {input.known}" if input.known else "",
        shell:
            "python3 -m analysis stress-matrix --records {input.records} {params.known} --out {params.prefix} "
            "> {log} 2>&1"
