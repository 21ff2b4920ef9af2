# Stage "run": one engine run per (test, scheme, kernel, n, variant).
#
# Timing fairness: `threads:` is the run's OpenMP thread count (`threads`, or `threads_by_n`;
# threads, mem_mb and runtime come from the cost model, pipelines/resources.smk), and Snakemake never schedules more
# threads than --cores, so with `--cores 2` and threads: 2 exactly one engine run executes at a
# time. Where runs do go side by side (threads: 1, or a bigger machine), each holds its own CPUs:
# run-engine takes `threads` CPUs nobody else holds (pipelines/core_slots.py, per-CPU locks shared
# by every study of this checkout) and restricts the engine's affinity to them; the run log names
# them. The report states the thread count of every run (from run_summary.json) and the CPU model
# (from /proc/cpuinfo).
#
# Failed runs: exit 2 (numerical failure, run_summary status "failed") and crashes still produce
# run_summary.json (a crash gets one written by pipelines/tools.py run-engine) and the rule succeeds, so the
# report shows them as failed. Exit 1 (bad input) fails the rule: that is a pipeline bug.


rule run:
    input:
        unpack(lambda w: engine_inputs()),
        params=f"{R}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/params.yml",
        ic=f"{R}/ics/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/ic.hdf5",
        scheme=scheme_inputs,
    output:
        summary=f"{R}/runs/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/{{variant}}/run_summary.json",
    log:
        f"{LOGS}/runs/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/{{variant}}.log",
    benchmark:
        f"{BENCH}/runs/{{test}}/{{scheme}}/{{kernel}}/n{{n}}/{{variant}}.tsv"
    threads: engine_threads(_run_cost)
    resources:
        mem_mb=engine_mem_mb(_run_cost),
        runtime=engine_runtime(_run_cost),
    params:
        sets=run_sets,
        rundir=lambda w: run_dir(w.test, w.scheme, w.kernel, w.n, w.variant),
    shell:
        "python3 -m pipelines.tools run-engine --arena {input.binary} --params {input.params} --threads {threads} "
        "--out-dir {params.rundir} {params.sets} > {log} 2>&1"
