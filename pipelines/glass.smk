# Stage "glass": grid -> arena relaxation -> glass file, per (scheme, kernel, N), as the paper does
# (each scheme relaxes its own glass with its own fixed parameters, configs/schemes/<scheme>.yaml).
# Mode fast (damped) or faithful (t = 100, docs/physics.md 5.1) from the config's glass section.


def _glass_mode_args():
    g = CFG["glass"]
    args = [f"--mode {g['mode']}"]
    if g["mode"] == "fast":
        if g.get("damping_crossings") is not None:
            args.append(f"--damping-crossings {g['damping_crossings']}")
        if g.get("end_crossings") is not None:
            args.append(f"--end-crossings {g['end_crossings']}")
    return " ".join(args)


rule grid:
    output:
        grid_file("{n}"),
    log:
        f"{LOGS}/grid/grid_{{n}}.log",
    benchmark:
        f"{BENCH}/grid/grid_{{n}}.tsv"
    params:
        jitter=CFG["glass"]["jitter"],
        seed=CFG["glass"]["seed"],
    shell:
        "{PY} -m ics grid --n {wildcards.n} --jitter {params.jitter} --seed {params.seed} "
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
    threads: THREADS
    params:
        mode=_glass_mode_args(),
        eta=CFG["eta"],
        sets=lambda w: scheme_sets(w.scheme),
        rundir=lambda w: glass_dir(w.scheme, w.kernel, w.n),
    shell:
        "({PY} -m ics glass-params --grid {input.grid} {params.mode} --scheme {wildcards.scheme} "
        "  --kernel {wildcards.kernel} --eta {params.eta} --output-dir . --out-params {output.params} && "
        " {TOOLS} run-engine --arena {input.binary} --params {output.params} --threads {threads} "
        "  --out-dir {params.rundir} --strict {params.sets} && "
        " {TOOLS} final-snapshot --summary {output.summary} --run-dir {params.rundir} "
        "  --require > {params.rundir}/final_snapshot.txt && "
        " {PY} -m ics glass-extract --snapshot $(cat {params.rundir}/final_snapshot.txt) "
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
    shell:
        "{PY} -m ics glass-quality --glass {input} --kernel {wildcards.kernel} > {output} 2> {log}"
