# Stage "build": the engine binary (cmake), and the engine version stamp the other stages depend on.
#
# The build rule exists only when the binary is missing or was built from other sources than the
# current ones, by content (its build record, build/bin/arena.sources, written by
# scripts/build.sh and by this rule; toolbox/engine.py): a commit of the README, a checkout or a
# `touch` that leaves the engine's sources as they were plans no build, and Snakemake's metadata
# triggers (a new header in the set of inputs, an edited rule) cannot plan a build that changes
# nothing, which matters because an invocation that builds cannot replan the runs behind it (the
# Snakefile's onsuccess says so). Nothing downstream depends on the binary's mtime (it is an
# `ancient` input, for ordering only); they depend on results/<study>/engine.version, which
# changes only when the engine sources' content (or, with engine.stamp: hash, the binary's
# SHA-256) changes. See common.smk.

if as_bool(CFG["engine"].get("build", True)) and engine_outdated():

    rule build:
        input:
            ENGINE_SOURCES,
        output:
            ARENA,
        log:
            "logs/build.log",
        # No benchmark file: Snakemake counts it as an output, and its mtime went stale whenever
        # scripts/build.sh rebuilt the binary.
        threads: workflow.cores
        resources:  # measured: 2.6 min on 2 cores from scratch (bench/study_time.md); g++ ~1 GB a job
            mem_mb=lambda w, threads: 1024 * threads + 512,
            runtime=60,
        params:
            root=lambda w: str(ROOT),  # the source tree (a function: it is the inputs' prefix)
        shell:
            # The digest is taken before the build, so that a source edited while it compiles
            # leaves the record stale (the next invocation builds again).
            "(digest=$(python3 -m toolbox.engine digest --root {params.root}) && "
            " cmake -S {params.root} -B {params.root}/build && "
            " cmake --build {params.root}/build -j{threads} --target arena && "
            " python3 -m toolbox.engine record --binary {output} --digest $digest) > {log} 2>&1"


rule engine_version:
    # Only runs when the stamp is missing (the binary did not exist when the workflow was parsed).
    input:
        ancient(ARENA),
    output:
        ENGINE_STAMP,
    log:
        f"{LOGS}/engine_version.log",
    benchmark:
        f"{BENCH}/engine_version.tsv"
    threads: 1
    resources:
        mem_mb=python_mem_mb(lambda w: 1),
        runtime=python_runtime(lambda w: 1),
    params:
        mode=STAMP_MODE,
    shell:
        "python3 -m pipelines.tools engine-stamp --arena {input} --mode {params.mode} --out {output} > {log} 2>&1"
