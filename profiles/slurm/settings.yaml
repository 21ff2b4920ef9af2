# SPH Arena on SLURM: this site's settings, in one place (profiles/slurm/README.md).
# The defaults work on any single-node cluster, e.g. scripts/slurm/local_cluster.sh.
# ARENA_SLURM_SETTINGS=/path/to/other.yaml uses another file instead of this one.
partition: null           # sbatch --partition (null: the cluster's default partition)
account: null             # sbatch --account (null: not passed)
qos: null                 # sbatch --qos (null: not passed)
node_cpus: null           # CPUs of one node; a job asking for more is refused at submission (null: from sinfo)
node_mem_mb: null         # memory of one node, MB (null: from sinfo)
max_time_minutes: null    # the partition's time limit (null: from sinfo). A rule whose runtime is longer is
                          # submitted with this limit and continues in the next allocation of the same job
default_runtime_minutes: 60   # --time of a rule without a `runtime` resource
default_mem_mb: 1000          # --mem of a rule without a `mem_mb` resource
signal_seconds: 300       # SIGTERM this long before the time limit (SLURM may send it up to 60 s earlier):
                          # time for one engine step and one restart file; at most half the job's limit
max_requeues: 50          # continuations of one job before it counts as failed
log_dir: logs/slurm       # one log per job: <log_dir>/<rule>/<wildcards>.<jobid>.log (under the working dir)
sbatch_extra: []          # more sbatch arguments, e.g. ["--constraint=avx512", "--exclusive"]
