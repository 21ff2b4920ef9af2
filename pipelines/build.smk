# Stage "build": the engine binary (cmake), and the engine version stamp the other stages depend on.
#
# The build rule's inputs are the engine sources, so it reruns only when they are newer than the
# binary. Nothing downstream depends on the binary's mtime (it is an `ancient` input, for ordering
# only); they depend on results/<study>/engine.version, which changes only when `arena --version` /
# `arena list` (or, with engine.stamp: hash, the binary's SHA-256) change. See common.smk.

ENGINE_SOURCES = sorted(
    str(p) for p in [ROOT / "CMakeLists.txt", ROOT / "engine" / "CMakeLists.txt",
                     *(ROOT / "engine" / "src").rglob("*")]
    if p.is_file() and p.suffix in ("", ".txt", ".cpp", ".hpp", ".h", ".cmake"))

if as_bool(CFG["engine"].get("build", True)):

    rule build:
        input:
            ENGINE_SOURCES,
        output:
            ARENA,
        log:
            "logs/build.log",
        benchmark:
            "results/benchmarks/build.tsv"
        threads: workflow.cores
        shell:
            "(cmake -S {ROOT} -B {ROOT}/build && "
            " cmake --build {ROOT}/build -j{threads} --target arena) > {log} 2>&1"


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
    params:
        mode=CFG["engine"].get("stamp", "version"),
    shell:
        "{TOOLS} engine-stamp --arena {input} --mode {params.mode} --out {output} > {log} 2>&1"
