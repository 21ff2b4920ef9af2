# Stage "glass": grid -> arena relaxation -> glass file, per (scheme, kernel, N), as the paper does
# (each scheme relaxes its own glass with its own fixed parameters, configs/schemes/<scheme>.yaml).
# Mode fast (damped) or faithful (t = 100, docs/physics.md 5.1) from the config's glass section.
# Sizes listed in glass.tile.sizes are instead k^3 copies of the base glass (ics glass-tile) with a
# short damped relaxation after tiling (rule glass_tile; its cost: `bash scripts/plan.sh`).

# Which sizes rule glass relaxes from a grid and which rule glass_tile builds (pipelines/resources.smk).
TILED_N = "|".join(str(n) for n in sorted(TILE["sizes"])) if TILE else None
RELAXED_N = f"(?!(?:{TILED_N})(?![0-9]))[0-9]+" if TILE else "[0-9]+"  # not a tiled size
if TILE and not TILE["relax_crossings"]:
    raise ValueError("glass.tile.relax_crossings must be > 0: the report shows every glass's relaxation")


rule grid:
    output:
        grid_file("{n}"),
    log:
        f"{LOGS}/grid/grid_{{n}}.log",
    benchmark:
        f"{BENCH}/grid/grid_{{n}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(glass_particles),
        runtime=python_runtime(glass_particles),
    params:
        jitter=CFG["glass"]["jitter"],
        seed=CFG["glass"]["seed"],
    shell:
        "python3 -m ics grid --n {wildcards.n} --jitter {params.jitter} --seed {params.seed} "
        "--out-ic {output} > {log} 2>&1"


rule glass:
    # One engine run: writes glass.yml, statistics.txt, run_summary.json and the final snapshot
    # into the glass run directory, then extracts the glass. A failed relaxation fails the rule.
    input:
        unpack(lambda w: engine_inputs()),
        grid=grid_file("{n}"),
        scheme=scheme_inputs,
    output:
        glass=glass_file("{scheme}", "{kernel}", "{n}"),
        stats=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/statistics.txt",
        summary=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/run_summary.json",
        params=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/glass.yml",
    log:
        f"{LOGS}/glass/{{scheme}}/{{kernel}}/n{{n}}.log",
    benchmark:
        f"{BENCH}/glass/{{scheme}}/{{kernel}}/n{{n}}.tsv"
    wildcard_constraints:
        n=RELAXED_N,
    threads: engine_threads(_glass_cost)
    resources:
        mem_mb=engine_mem_mb(_glass_cost),
        runtime=engine_runtime(_glass_cost),
    params:
        mode=_glass_mode_args(),
        eta=CFG["eta"],
        sets=lambda w: scheme_sets(w.scheme),
        rundir=lambda w: glass_dir(w.scheme, w.kernel, w.n),
    shell:
        "(python3 -m ics glass-params --grid {input.grid} {params.mode} --scheme {wildcards.scheme} "
        "  --kernel {wildcards.kernel} --eta {params.eta} --output-dir . --out-params {output.params} && "
        " python3 -m pipelines.tools run-engine --arena {input.binary} --params {output.params} --threads {threads} "
        "  --out-dir {params.rundir} --strict {params.sets} && "
        " python3 -m pipelines.tools final-snapshot --summary {output.summary} --run-dir {params.rundir} "
        "  --require > {params.rundir}/final_snapshot.txt && "
        " python3 -m ics glass-extract --snapshot $(cat {params.rundir}/final_snapshot.txt) "
        "  --out {output.glass}) > {log} 2>&1"


rule glass_quality:
    input:
        glass_file("{scheme}", "{kernel}", "{n}"),
    output:
        f"{R}/glass/{{scheme}}/{{kernel}}/quality_{{n}}.json",
    log:
        f"{LOGS}/glass/{{scheme}}/{{kernel}}/quality_{{n}}.log",
    benchmark:
        f"{BENCH}/glass/{{scheme}}/{{kernel}}/quality_{{n}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(glass_particles),
        runtime=python_runtime(glass_particles),
    shell:
        "python3 -m ics glass-quality --glass {input} --kernel {wildcards.kernel} > {output} 2> {log}"


if TILE:

    rule glass_tile:
        # k^3 copies of the base glass (ics glass-tile, ics/tiled_glass.py), then a short damped
        # relaxation (fast mode, glass.tile.relax_crossings spacing crossing times) that lets the
        # copies decorrelate; same outputs as rule glass.
        input:
            unpack(lambda w: engine_inputs()),
            base=lambda w: glass_file(w.scheme, w.kernel, TILE["base"]),
            scheme=scheme_inputs,
        output:
            glass=glass_file("{scheme}", "{kernel}", "{n}"),
            stats=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/statistics.txt",
            summary=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/run_summary.json",
            params=f"{R}/glass/{{scheme}}/{{kernel}}/n{{n}}/glass.yml",
            # outside the run directory, whose .hdf5 files run-engine clears
            tiled=temp(f"{R}/glass/{{scheme}}/{{kernel}}/tiled_{{n}}.hdf5"),
        log:
            f"{LOGS}/glass/{{scheme}}/{{kernel}}/n{{n}}.log",
        benchmark:
            f"{BENCH}/glass/{{scheme}}/{{kernel}}/n{{n}}.tsv"
        wildcard_constraints:
            n=TILED_N,
        threads: engine_threads(_tile_relax_cost)
        resources:
            mem_mb=engine_mem_mb(_tile_relax_cost),
            runtime=engine_runtime(_tile_relax_cost),
        params:
            copies=lambda w: int(w.n) // TILE["base"],
            relax=f"--mode fast --end-crossings {TILE['relax_crossings'] if TILE else 0}",
            eta=CFG["eta"],
            sets=lambda w: scheme_sets(w.scheme),
            rundir=lambda w: glass_dir(w.scheme, w.kernel, w.n),
        shell:
            "(python3 -m ics glass-tile --glass {input.base} --copies {params.copies} --n {wildcards.n} "
            "  --out {output.tiled} && "
            " python3 -m ics glass-params --grid {output.tiled} {params.relax} "
            "  --scheme {wildcards.scheme} --kernel {wildcards.kernel} --eta {params.eta} --output-dir . "
            "  --out-params {output.params} && "
            " python3 -m pipelines.tools run-engine --arena {input.binary} --params {output.params} --threads {threads} "
            "  --out-dir {params.rundir} --strict {params.sets} && "
            " python3 -m pipelines.tools final-snapshot --summary {output.summary} --run-dir {params.rundir} "
            "  --require > {params.rundir}/final_snapshot.txt && "
            " python3 -m ics glass-extract --snapshot $(cat {params.rundir}/final_snapshot.txt) "
            "  --out {output.glass}) > {log} 2>&1"
