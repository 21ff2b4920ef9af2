# Stage "score": one JSON record per run (analysis score), extended by the pipeline with the run's
# label, variant, status and failure reason. A failed run gets a record with status "failed" and no
# L1 values. Then the study's scores CSV (one row per run).


rule score:
    input:
        unpack(score_inputs),
    output:
        score_file("{test}", "{scheme}", "{kernel}", "{n}", "{variant}"),
    log:
        f"{LOGS}/scores/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/{{variant}}.log",
    benchmark:
        f"{BENCH}/scores/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/{{variant}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(run_particles),
        runtime=python_runtime(run_particles),
    params:
        reference=lambda w, input: f"--reference {input.reference}" if w.test == "evrard" else "",
        label=score_label,
        options=f"--sod-variant {CFG['score']['sod_variant']} "
                f"--gresho-radius {CFG['score']['gresho_radius']}",
    shell:
        "python3 -m pipelines.tools score --test {wildcards.test} --summary {input.summary} {params.reference} "
        "--n {wildcards.n} --scheme {wildcards.scheme} --kernel {wildcards.kernel} "
        "--variant '{wildcards.variant}' --label '{params.label}' {params.options} "
        "--out {output} > {log} 2>&1"


rule scores_csv:
    input:
        [score_file(r["test"], r["scheme"], r["kernel"], r["n"], r["variant"]) for r in RUNS],
    output:
        f"{R}/scores.csv",
    log:
        f"{LOGS}/scores_csv.log",
    benchmark:
        f"{BENCH}/scores_csv.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(lambda w: len(RUNS)),
        runtime=python_runtime(lambda w: len(RUNS)),
    shell:
        "python3 -m analysis collect-scores --records {input} --out {output} > {log} 2>&1"
