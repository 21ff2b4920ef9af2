#!/usr/bin/python3
"""Submit one Snakemake job to SLURM (the profile's ``cluster:`` command); print its job id.

Snakemake calls ``submit.py JOBSCRIPT``. The job's rule, wildcards, threads and resources are the
JSON on the jobscript's ``# properties =`` line. The request:
  --cpus-per-task = threads, --mem = resources.mem_mb, --time = resources.runtime (minutes),
  each checked against the node size and capped at the partition's time limit (settings.yaml,
  or sinfo where a setting is null). A run longer than the limit gets the limit: the job is
  signalled (--signal=B:TERM@...) before it, and jobscript.sh makes it continue (README.md).
  --requeue and --open-mode=append: the continuations of a job share its id and its log.
A job that cannot fit a node is refused here, with a message naming the rule and the setting.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent


class SubmitError(Exception):
    pass


def load_settings() -> dict:
    path = Path(os.environ.get("ARENA_SLURM_SETTINGS") or HERE / "settings.yaml")
    try:
        settings = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as e:
        raise SubmitError(f"{path}: cannot read the SLURM settings ({e})")
    if not isinstance(settings, dict):
        raise SubmitError(f"{path}: expected a mapping of settings")
    return settings


def job_properties(jobscript: str) -> dict:
    with open(jobscript, encoding="utf-8") as f:
        for line in f:
            if line.startswith("# properties = "):
                return json.loads(line[len("# properties = "):])
    raise SubmitError(f"{jobscript}: no '# properties =' line (not a Snakemake jobscript)")


def slurm_minutes(text: str) -> int | None:
    """A SLURM time ('infinite', 'M', 'M:S', 'H:M:S', 'D-H', 'D-H:M', 'D-H:M:S') in whole minutes."""
    text = text.strip()
    if text in ("infinite", "UNLIMITED", "n/a", ""):
        return None
    days, _, rest = text.rpartition("-")
    parts = [int(p) for p in rest.split(":")]
    if days:
        h, m, s = (parts + [0, 0])[:3]
    elif len(parts) == 3:
        h, m, s = parts
    else:
        h, (m, s) = 0, (parts + [0])[:2]
    seconds = ((int(days or 0) * 24 + h) * 60 + m) * 60 + s
    return max(1, -(-seconds // 60))


def partition_limits(partition: str | None) -> dict:
    """CPUs and memory of the partition's largest node and its time limit, from sinfo."""
    cmd = ["sinfo", "-h", "-N", "-o", "%P|%c|%m|%l"]
    if partition:
        cmd += ["-p", partition]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SubmitError(f"sinfo failed: {proc.stderr.strip()}")
    rows = [line.split("|") for line in proc.stdout.splitlines() if line.strip()]
    if not partition:
        rows = [r for r in rows if r[0].endswith("*")]  # the default partition
    if not rows:
        raise SubmitError(f"sinfo lists no node in partition {partition or '(default)'}")
    return {"cpus": max(int(re.sub(r"\D", "", r[1])) for r in rows),
            "mem_mb": max(int(re.sub(r"\D", "", r[2])) for r in rows),
            "minutes": slurm_minutes(rows[0][3])}


def _int(value, what: str, rule: str) -> int:
    try:
        return int(float(value))
    except (TypeError, ValueError):
        raise SubmitError(f"rule {rule}: {what} = {value!r} is not a number")


def log_name(props: dict) -> tuple[str, str]:
    """(rule or group name, a file-name-safe label of its wildcards)."""
    name = props.get("rule") or f"group-{props.get('groupid', 'job')}"
    wildcards = props.get("wildcards") or {}
    label = ".".join(str(v) for v in wildcards.values()) or f"job{props.get('jobid', '')}"
    return name, re.sub(r"[^A-Za-z0-9._+-]", "_", label)


def sbatch_command(props: dict, settings: dict, limits_of=partition_limits) -> list[str]:
    rule, label = log_name(props)
    resources = props.get("resources") or {}
    partition = settings.get("partition")
    need_sinfo = any(settings.get(k) is None for k in ("node_cpus", "node_mem_mb", "max_time_minutes"))
    limits = limits_of(partition) if need_sinfo else {}
    node_cpus = settings.get("node_cpus") or limits.get("cpus")
    node_mem = settings.get("node_mem_mb") or limits.get("mem_mb")
    max_minutes = settings.get("max_time_minutes") or limits.get("minutes")

    threads = _int(props.get("threads", 1), "threads", rule)
    mem_mb = _int(resources.get("mem_mb") or settings.get("default_mem_mb", 1000), "mem_mb", rule)
    runtime = _int(resources.get("runtime") or settings.get("default_runtime_minutes", 60), "runtime", rule)
    if node_cpus and threads > int(node_cpus):
        raise SubmitError(f"rule {rule} ({label}): threads = {threads} but a node has {node_cpus} CPUs "
                          "(profiles/slurm/settings.yaml node_cpus); lower the study's threads")
    if node_mem and mem_mb > int(node_mem):
        raise SubmitError(f"rule {rule} ({label}): mem_mb = {mem_mb} but a node has {node_mem} MB "
                          "(profiles/slurm/settings.yaml node_mem_mb)")
    minutes = min(runtime, int(max_minutes)) if max_minutes else runtime
    signal_seconds = min(int(settings.get("signal_seconds", 300)), minutes * 60 // 2)

    log_dir = Path(settings.get("log_dir") or "logs/slurm") / rule
    log_dir.mkdir(parents=True, exist_ok=True)
    cmd = ["sbatch", "--parsable", f"--job-name=arena.{rule}", "--nodes=1", "--ntasks=1",
           f"--cpus-per-task={threads}", f"--mem={mem_mb}M", f"--time={minutes}",
           f"--signal=B:TERM@{signal_seconds}", "--requeue", "--open-mode=append",
           f"--output={log_dir.resolve()}/{label}.%j.log"]
    for key in ("partition", "account", "qos"):
        if settings.get(key):
            cmd.append(f"--{key}={settings[key]}")
    cmd += [str(a) for a in settings.get("sbatch_extra") or []]
    return cmd


def main(argv: list[str]) -> int:
    if len(argv) < 1:
        print("usage: submit.py JOBSCRIPT", file=sys.stderr)
        return 1
    jobscript = argv[-1]
    try:
        settings = load_settings()
        cmd = sbatch_command(job_properties(jobscript), settings) + [jobscript]
    except SubmitError as e:
        print(f"submit.py: {e}", file=sys.stderr)
        return 1
    # The job inherits this environment (sbatch's default --export=ALL; naming variables in
    # --export instead makes slurmd rebuild the user's login environment, 6 s per job here).
    env = dict(os.environ, ARENA_MAX_REQUEUES=str(int(settings.get("max_requeues", 50))))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        print(f"submit.py: {' '.join(cmd)}: {proc.stderr.strip()}", file=sys.stderr)
        return proc.returncode
    print(proc.stdout.strip().split(";")[0])  # --parsable: "jobid" or "jobid;cluster"
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
