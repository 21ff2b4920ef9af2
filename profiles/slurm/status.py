#!/usr/bin/python3
"""The state of one SLURM job for Snakemake (the profile's ``cluster-status:`` command).

``status.py JOBID`` prints ``running``, ``success`` or ``failed``. It asks the controller
(``scontrol show job``), which knows a job while it is queued or running and for MinJobAge
seconds after it ended (300 by default), so it works without an accounting database. A job the
controller has forgotten is looked up with ``sacct`` where accounting exists; otherwise it counts
as failed (Snakemake then reruns it; its outputs, if complete, are simply remade).
A requeued job (a continuation, jobscript.sh) is PENDING again under the same id: running.
If the controller does not answer, the job is reported running and the next check asks again.
"""

from __future__ import annotations

import re
import subprocess
import sys

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_FED",
           "REQUEUE_HOLD", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"}


def classify(state: str, requeue: bool) -> str:
    state = state.rstrip("+").split()[0] if state else ""
    if state == "COMPLETED":
        return "success"
    if state in RUNNING or (state == "PREEMPTED" and requeue):  # preempted with --requeue: back in the queue
        return "running"
    return "failed"  # FAILED, TIMEOUT, CANCELLED, NODE_FAIL, OUT_OF_MEMORY, BOOT_FAIL, DEADLINE, ...


def from_scontrol(jobid: str) -> str | None:
    proc = subprocess.run(["scontrol", "-o", "show", "job", jobid], capture_output=True, text=True)
    if proc.returncode != 0:
        if "Invalid job id" in proc.stderr:
            return None
        print(f"status.py: scontrol show job {jobid}: {proc.stderr.strip()} (reporting running)", file=sys.stderr)
        return "running"
    state = re.search(r"\bJobState=(\S+)", proc.stdout)
    requeue = re.search(r"\bRequeue=1\b", proc.stdout) is not None
    return classify(state.group(1) if state else "", requeue)


def from_sacct(jobid: str) -> str | None:
    try:
        proc = subprocess.run(["sacct", "-n", "-X", "-P", "-j", jobid, "-o", "State"],
                              capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    states = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    return classify(states[-1], False) if proc.returncode == 0 and states else None


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: status.py JOBID", file=sys.stderr)
        return 1
    jobid = argv[0].split(";")[0]
    status = from_scontrol(jobid) or from_sacct(jobid)
    if status is None:
        print(f"status.py: job {jobid} is unknown to scontrol and sacct: counted as failed", file=sys.stderr)
        status = "failed"
    print(status)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
