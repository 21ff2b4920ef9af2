#!/usr/bin/env bash
# A real single-node SLURM cluster on localhost, from Debian's slurm-wlm and munge, for the tests of
# profiles/slurm (pipelines/tests/test_slurm*.py) and for trying the profile by hand.
#
#   bash scripts/slurm/local_cluster.sh start DIR [--max-time MINUTES] [--partition NAME]
#   source DIR/env.sh        # SLURM_CONF (+ PATH unchanged): sbatch, squeue, ... talk to this cluster
#   bash scripts/slurm/local_cluster.sh stop DIR
#
# Everything lives in DIR: slurm.conf, a fresh munge key, munged's socket, the daemons' state, spool,
# logs and PID files. Ports are picked free at start, so several clusters can run side by side and
# none touches /etc/slurm or the system's munged. `stop` ends the three daemons by the PIDs their
# own PID files hold (nothing else). One node: this machine's CPUs, sockets, cores and memory as
# `slurmd -C` reports them; select/cons_tres with CR_Core_Memory (cores and --mem are allocated);
# proctrack/linuxproc and task/none (no cgroups); no accounting database (no slurmdbd, so no sacct).
# The partition's MaxTime (default UNLIMITED) is --max-time. Runs as root (SlurmUser root) or as any
# other user (the daemons and every job then run as that user). Start to ready takes a few seconds.
set -euo pipefail

usage() { echo "usage: $0 start DIR [--max-time MINUTES] [--partition NAME] | stop DIR | status DIR" >&2; exit 1; }
[ $# -ge 2 ] || usage
action=$1
dir=$2
shift 2
max_time=UNLIMITED
partition=debug
while [ $# -gt 0 ]; do
  case $1 in
    --max-time) max_time=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    *) usage ;;
  esac
done

for tool in munged slurmctld slurmd scontrol sinfo; do
  command -v "$tool" >/dev/null || { echo "local_cluster: $tool not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
done

pid_of() { [ -s "$dir/run/$1.pid" ] && cat "$dir/run/$1.pid"; }
alive() { local pid; pid=$(pid_of "$1") && kill -0 "$pid" 2>/dev/null; }

stop() {
  # Jobs first (slurmd leaves running jobs alone when it stops), then slurmd, the controller, munge.
  if alive slurmctld; then
    local jobs
    jobs=$(SLURM_CONF=$dir/slurm.conf squeue -h -o %i 2>/dev/null || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      SLURM_CONF=$dir/slurm.conf scancel $jobs 2>/dev/null || true
      for _ in $(seq 150); do
        [ -z "$(SLURM_CONF=$dir/slurm.conf squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.2
      done
    fi
  fi
  for daemon in slurmd slurmctld munged; do
    local pid
    pid=$(pid_of "$daemon") || continue
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "local_cluster: $daemon ($pid) did not stop on TERM in 10 s; sending KILL" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$dir/run/$daemon.pid"
  done
}

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...: poll every 0.2 s
  local seconds=$1 what=$2
  shift 2
  for _ in $(seq $((seconds * 5))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.2; done
  echo "local_cluster: $what not ready after $seconds s (logs in $dir/log)" >&2
  tail -n 20 "$dir"/log/*.log >&2 || true
  stop
  exit 1
}

start() {
  if alive slurmctld || alive slurmd || alive munged; then
    echo "local_cluster: a cluster is already running in $dir (stop it first)" >&2
    exit 1
  fi
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  mkdir -p "$dir"/{munge,state,spool,log,run}
  chmod 700 "$dir/munge"
  local user node host hw ctld_port slurmd_port
  user=$(id -un)
  node=$(hostname -s)
  # CPUs=.. Boards=.. SocketsPerBoard=.. CoresPerSocket=.. ThreadsPerCore=.. RealMemory=..
  hw=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]* //')
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done

  # A fresh key per cluster: nothing outside DIR can talk to it.
  head -c 1024 /dev/urandom > "$dir/munge/munge.key"
  chmod 400 "$dir/munge/munge.key"
  munged --force --socket="$dir/run/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munge.seed"
  wait_for 10 munged test -S "$dir/run/munge.socket"

  cat > "$dir/slurm.conf" <<EOF
# Written by scripts/slurm/local_cluster.sh: a single-node test cluster in $dir.
ClusterName=arena-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
# cred_expire: also how long a requeued job waits before it may start again (default 120 s).
AuthInfo=socket=$dir/run/munge.socket,cred_expire=5
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd-%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
# The scheduler looks at pending jobs every second (a test cluster: eligible jobs start at once).
SchedulerParameters=sched_interval=1,bf_interval=1
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
# Batch jobs may requeue themselves (profiles/slurm: a run stopped before its time limit continues).
JobRequeue=1
# Finished jobs stay visible to squeue/scontrol this long (there is no accounting database).
MinJobAge=3600
# Seconds between the time-limit signal (TERM) and KILL.
KillWait=10
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node $hw State=UNKNOWN
PartitionName=$partition Nodes=$node Default=YES MaxTime=$max_time State=UP OverSubscribe=NO
EOF
  cat > "$dir/env.sh" <<EOF
export SLURM_CONF=$dir/slurm.conf
EOF
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -f "$dir/slurm.conf"
  wait_for 20 slurmctld scontrol ping
  slurmd -f "$dir/slurm.conf" -N "$node"
  node_idle() { sinfo -h -N -n "$node" -o %t | grep -qx 'idle'; }
  wait_for 30 "the node $node" node_idle
  echo "local_cluster: up in $dir (partition $partition, MaxTime $max_time, node $node: $hw)"
  echo "local_cluster: export SLURM_CONF=$dir/slurm.conf   # or: source $dir/env.sh"
}

case $action in
  start) start ;;
  stop) stop; echo "local_cluster: stopped ($dir)" ;;
  status) for d in munged slurmctld slurmd; do
            if alive "$d"; then echo "$d running (pid $(pid_of "$d"))"; else echo "$d not running"; fi
          done ;;
  *) usage ;;
esac
