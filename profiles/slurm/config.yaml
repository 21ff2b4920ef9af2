# Snakemake 7 profile: every job of the study is a SLURM batch job (profiles/slurm/README.md).
#   snakemake --profile profiles/slurm --configfile configs/full.yaml
# The site's settings (partition, account, QOS, node size, time limit) are in settings.yaml.
cluster: submit.py                 # sbatch --parsable with the rule's threads, mem_mb and runtime
cluster-status: status.py          # scontrol/squeue (no accounting database needed)
cluster-cancel: scancel            # Ctrl-C cancels the submitted jobs
jobscript: jobscript.sh            # forwards the time-limit TERM to the engine; requeues on exit 3
jobs: 200                          # jobs submitted at once
max-status-checks-per-second: 10
latency-wait: 60                   # seconds to wait for outputs to show on a shared file system
restart-times: 0                   # failed jobs are not resubmitted (continuations are requeues)
keep-going: true                   # a failed job does not stop the independent ones
rerun-incomplete: true
printshellcmds: true
