# Stage "report": figures (analysis plot-profile, plot-convergence, plot-glass-energy) and the
# report page results/<study>/report/index.html (+ report.pdf, images beside it).
rule profile_figure:
    input:
        unpack(profile_inputs),
    output:
        png=f"{FIG}/profile_{{test}}_{{kernel}}.png",
        pdf=f"{FIG}/profile_{{test}}_{{kernel}}.pdf",
    log:
        f"{LOGS}/figures/profile_{{test}}_{{kernel}}.log",
    benchmark:
        f"{BENCH}/figures/profile_{{test}}_{{kernel}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(largest_run_particles),
        runtime=python_runtime(largest_run_particles),
    params:
        reference=lambda w, input: f"--reference {input.reference}" if w.test == "evrard" else "",
        prefix=lambda w: f"{FIG}/profile_{w.test}_{w.kernel}",
        schemes=lambda w: " ".join(r["scheme"] for r in fiducial_runs(w.test, w.kernel)),
        options=f"--sod-variant {CFG['score']['sod_variant']} "
                f"--gresho-radius {CFG['score']['gresho_radius']}",
    shell:
        "python3 -m pipelines.tools profile --test {wildcards.test} --summaries {input.summaries} "
        "--schemes {params.schemes} {params.reference} "
        "{params.options} --out {params.prefix} > {log} 2>&1"


rule convergence_figure:
    input:
        lambda w: [score_file(r["test"], r["scheme"], r["kernel"], r["n"], BASE)
                   for r in base_runs(w.test, w.kernel)],
    output:
        png=f"{FIG}/convergence_{{test}}_{{kernel}}.png",
        pdf=f"{FIG}/convergence_{{test}}_{{kernel}}.pdf",
    log:
        f"{LOGS}/figures/convergence_{{test}}_{{kernel}}.log",
    benchmark:
        f"{BENCH}/figures/convergence_{{test}}_{{kernel}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(lambda w: len(RUNS)),
        runtime=python_runtime(lambda w: len(RUNS)),
    params:
        prefix=lambda w: f"{FIG}/convergence_{w.test}_{w.kernel}",
        fiducial=lambda w: fiducial(w.test),
        muted=" ".join(CFG["report"].get("muted") or []),
    shell:
        "python3 -m pipelines.tools convergence --test {wildcards.test} --kernel {wildcards.kernel} --records {input} "
        "--fiducial {params.fiducial} --muted {params.muted} --out {params.prefix} > {log} 2>&1"


rule glass_figure:
    input:
        glass_figure_inputs,
    output:
        png=f"{FIG}/glass_energy_{{kernel}}_n{{n}}.png",
        pdf=f"{FIG}/glass_energy_{{kernel}}_n{{n}}.pdf",
    log:
        f"{LOGS}/figures/glass_energy_{{kernel}}_n{{n}}.log",
    benchmark:
        f"{BENCH}/figures/glass_energy_{{kernel}}_n{{n}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(lambda w: len(GLASSES)),
        runtime=python_runtime(lambda w: len(GLASSES)),
    params:
        prefix=lambda w: f"{FIG}/glass_energy_{w.kernel}_n{w.n}",
        labels=lambda w: " ".join(s for s, k, g in GLASSES if k == w.kernel and g == int(w.n)),
    shell:
        "python3 -m analysis plot-glass-energy --stats {input} --labels {params.labels} "
        "--out {params.prefix} > {log} 2>&1"


rule report:
    input:
        records=[score_file(r["test"], r["scheme"], r["kernel"], r["n"], r["variant"]) for r in RUNS],
        csv=[f"{R}/scores.csv"] if RUNS else [],
        stress=stress_records(),  # pipelines/stress.smk (empty unless the config has `stress:`)
        stress_known=stress_known_files(),
        figures=report_figures(),
        glass_summaries=[f"{glass_dir(s, k, g)}/run_summary.json" for s, k, g in GLASSES],
        glass_quality=[f"{R}/glass/{s}/{k}/quality_{g}.json" for s, k, g in GLASSES],
        stamp=ENGINE_STAMP,
        configs=CONFIG_FILES,
        schemes=[scheme_file(s) for s in SCHEMES if Path(scheme_file(s)).exists()],
    output:
        html=f"{R}/report/index.html",
        pdf=f"{R}/report/report.pdf",
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(lambda w: len(RUNS) + len(GLASSES)),
        runtime=python_runtime(lambda w: len(RUNS) + len(GLASSES)),
    params:
        study=STUDY,
        outdir=lambda w, output: os.path.dirname(output.html),
        fiducial=" ".join(f"{t}={fiducial(t)}" for t in TESTS),
        title=CFG["report"].get("title", "SPH Arena study"),
        scan_params=" ".join(s["parameter"] for s in SCANS) or "none",
        stress_known=lambda w, input: f"--stress-known {input.stress_known}" if input.stress_known else "",
    shell:
        "python3 -m analysis report --study {params.study} --title '{params.title}' --records {input.records} "
        "--stress-records {input.stress} {params.stress_known} --figures {input.figures} --glass-summaries {input.glass_summaries} "
        "--glass-quality {input.glass_quality} --engine-stamp {input.stamp} "
        "--configs {input.configs} {input.schemes} --fiducial {params.fiducial} "
        "--out-dir {params.outdir} > {log} 2>&1"
