# Stage "ics": the initial conditions and the engine parameter file of each (test, scheme, kernel, n).
# Per-test engine settings (end times, dt_max, the limiter on for Sedov and Sod and off for Gresho
# and Evrard, gravity for Evrard) come from the ics tools' parameter files (docs/physics.md 5).
# Sod label n needs the glasses 2n (left) and n (right); Evrard needs no glass.


rule ic:
    input:
        unpack(ic_glass_inputs),
    output:
        ic=f"{R}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/ic.hdf5",
        params=f"{R}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/params.yml",
    log:
        f"{LOGS}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}.log",
    benchmark:
        f"{BENCH}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(run_particles),
        runtime=python_runtime(run_particles),
    params:
        command=lambda w, input: ic_command(w, input),
        eta=CFG["eta"],
    shell:
        "python3 -m ics {params.command} --scheme {wildcards.scheme} --kernel {wildcards.kernel} "
        "--eta {params.eta} --out-ic {output.ic} --out-params {output.params} > {log} 2>&1"


rule evrard_reference:
    output:
        f"results/reference/evrard_{{shells}}.txt",
    log:
        "logs/reference/evrard_{shells}.log",
    benchmark:
        "results/benchmarks/reference/evrard_{shells}.tsv"
    threads: 1
    resources:  # a 1D ODE solution on `shells` shells: priced as a job of that many particles
        mem_mb=python_mem_mb(lambda w: int(w.shells)),
        runtime=python_runtime(lambda w: int(w.shells)),
    shell:
        "python3 -m analysis evrard-reference --shells {wildcards.shells} --out {output} > {log} 2>&1"
