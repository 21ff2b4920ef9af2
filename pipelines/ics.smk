# Stage "ics": the initial conditions and the engine parameter file of each (test, scheme, kernel, n).
# Per-test engine settings (end times, dt_max, the limiter on for Sedov and Sod and off for Gresho
# and Evrard, gravity for Evrard) come from the ics tools' parameter files (docs/physics.md 5).
# Sod label n needs the glasses 2n (left) and n (right); Evrard needs no glass.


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
        "{PY} -m ics {params.command} --scheme {wildcards.scheme} --kernel {wildcards.kernel} "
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
        "{PY} -m analysis evrard-reference --shells {wildcards.shells} --out {output} > {log} 2>&1"
