#!/bin/bash
# properties = {properties}
# SPH Arena's SLURM job script (a Snakemake jobscript template: doubled braces are literal).
# It runs one Snakemake job and turns an engine run stopped before the time limit into a continued
# run of the same SLURM job (profiles/slurm/README.md, "Runs longer than the time limit"):
#  - submit.py asks for --signal=B:TERM@<seconds>: SLURM sends TERM to this shell only, some time
#    before the limit (also `scancel --batch --signal=TERM JOBID` by hand). The trap passes it to
#    the engine alone, through the PID that tools.py run-engine writes into $ARENA_ENGINE_CONTROL
#    (pipelines/continuation.py); the engine finishes its step, writes a restart file, exits 3.
#  - If the job failed and the engine's exit code was 3, the job requeues itself (scontrol
#    requeue: same job id, so Snakemake keeps waiting on it); the requeued job runs the same rule,
#    and run-engine continues with arena run --restart. Exit 1 or 2 (a real failure) is never
#    requeued: the job fails and Snakemake reports it.
set -u
control=$(mktemp -d "${{TMPDIR:-/tmp}}/arena-job-${{SLURM_JOB_ID:-none}}.XXXXXX")
export ARENA_ENGINE_CONTROL=$control
# SLURM already gives each job its own CPUs; run-engine's per-CPU locks (pipelines/core_slots.py)
# are then shared only by the jobs on this node, so a job never waits for a process outside SLURM
# (it would not stop on the time-limit signal while it waits).
export ARENA_CORE_LOCKS=${{ARENA_CORE_LOCKS:-${{TMPDIR:-/tmp}}/arena-cores-slurm-$(id -u)}}
note() {{ echo "arena-job $(date -u +%FT%TZ) job ${{SLURM_JOB_ID:-?}} (continuation ${{SLURM_RESTART_COUNT:-0}}): $*"; }}

on_term() {{
  note "SIGTERM: asking the engine to write a restart file and stop"
  touch "$control/terminate"
  if [ -s "$control/engine.pid" ]; then kill -TERM "$(cat "$control/engine.pid")" 2>/dev/null || true; fi
}}
trap on_term TERM

note "start on $(hostname -s)"
( {exec_job} ) &
child=$!
# `wait` returns early when the trap runs; a finished child stays a zombie (kill -0 succeeds) until
# the next wait reaps it and returns its status.
while :; do
  wait "$child"
  status=$?
  kill -0 "$child" 2>/dev/null || break
done
engine_exit=$(cat "$control/exit_code" 2>/dev/null || echo none)
rm -rf "$control"
note "done: job exit $status, engine exit $engine_exit"

if [ "$status" -ne 0 ] && [ "$engine_exit" = 3 ]; then
  max=${{ARENA_MAX_REQUEUES:-50}}
  if [ "${{SLURM_RESTART_COUNT:-0}}" -ge "$max" ]; then
    note "stopped again after $max continuations (ARENA_MAX_REQUEUES): failing"
    exit 1
  fi
  note "the engine stopped with a restart file: requeueing this job to continue"
  trap '' TERM
  if scontrol requeue "$SLURM_JOB_ID"; then
    sleep 600 &  # SLURM ends this allocation now; the requeued job starts from the top
    wait $!
  fi
  note "scontrol requeue $SLURM_JOB_ID failed: failing"
  exit 1
fi
exit "$status"
