# SPH Arena study pipeline (Snakemake 7). Stages, one file each under pipelines/:
#   build -> glass -> ics -> run -> score -> report        (docs: pipelines/README.md)
#   stress: grid -> ics -> run -> classify -> matrix -> report (configs/stress.yaml)
#
#   snakemake --cores 2                                 # the default study (configs/study.yaml)
#   snakemake --cores 2 --configfile configs/tiny.yaml  # another study
#   snakemake -n --configfile configs/full.yaml         # the plan only
#
# Outputs: results/<study>/ (report/index.html, report.pdf, scores.csv), logs/<study>/.

include: "pipelines/common.smk"
include: "pipelines/resources.smk"  # threads, mem_mb, runtime of every rule (the cost model)
include: "pipelines/build.smk"
include: "pipelines/glass.smk"
include: "pipelines/ics.smk"
include: "pipelines/run.smk"
include: "pipelines/score.smk"
include: "pipelines/stress.smk"   # the stress suite: only with a non-empty `stress:` config section
include: "pipelines/report.smk"


rule all:
    input:
        all_targets(),
    default_target: True


onsuccess:
    # The runs are planned from the engine stamp read at parse time (pipelines/common.smk); if the
    # build rule changed the engine during this invocation, they have not been rerun yet.
    if ENGINE_TEXT is not None and engine_stamp_text() != ENGINE_TEXT:
        print("The engine was rebuilt during this invocation: run the same command again to rerun "
              "what depends on it (results/<study>/engine.version has changed).")
