#!/bin/bash
# SWIFT as the reference for the arena's Noh and cold-collapse stress scenes (bench/swift_reference.md).
#   bench/swift_reference.sh run CODE SCENE SCHEME N [ARGS]  CODE swift|arena, SCENE noh|cold-collapse,
#       SCHEME the arena's name (pu = SWIFT pressure-energy); ARGS go to the binary (e.g. --set k=v);
#       run dir $RUNS/SCENE-N/CODE-SCHEME$TAG
#   bench/swift_reference.sh score RUNDIR SCENE        error / drift / shell figures of one run
# Environment: SWIFT_ROOT (SWIFT build dirs build-<swift scheme>/swift, default /tmp/swift21),
# ARENA (arena binary, default /tmp/swift21/arena), RUNS (run dirs, default /tmp/swift21/runs).
# Both codes read the same IC (python3 -m ics, as the stress pipeline) and the same SWIFT parameter
# file below (the arena reads SWIFT's files, docs/parameters.md "SWIFT parameter files").
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
SWIFT_ROOT=${SWIFT_ROOT:-/tmp/swift21}
ARENA=${ARENA:-/tmp/swift21/arena}
RUNS=${RUNS:-/tmp/swift21/runs}
PY=/usr/bin/python3

swift_name() { case $1 in pu) echo pressure-energy ;; *) echo "$1" ;; esac; }

write_params() {  # $1 scene, $2 dir: the SWIFT parameter file (values of the stress snapshots' Parameters;
  # block style only: SWIFT's parser does not read YAML flow maps)
  local units="InternalUnitSystem:
  UnitMass_in_cgs: 1
  UnitLength_in_cgs: 1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs: 1
  UnitTemp_in_cgs: 1"
  if [ "$1" = noh ]; then
    cat > "$2/params.yml" <<EOF
MetaData:
  run_name: noh
$units
TimeIntegration:
  time_begin: 0.
  time_end: 0.6
  dt_min: 1e-9
  dt_max: 1e-2
Snapshots:
  basename: noh
  time_first: 0.2
  delta_time: 0.2
Statistics:
  delta_time: 1e-2
SPH:
  resolution_eta: 1.2348
  CFL_condition: 0.1
  h_tolerance: 1e-4
  max_volume_change: 1.4
InitialConditions:
  file_name: ./ic.hdf5
  periodic: 0
EOF
  else
    printf '# Time\n0.5\n1.0\n1.1\n1.2\n1.25\n1.28\n1.3\n' > "$2/output_list.txt"
    cat > "$2/params.yml" <<EOF
MetaData:
  run_name: cold_collapse
$units
PhysicalConstants:
  G: 1.0
TimeIntegration:
  time_begin: 0.
  time_end: 1.3
  dt_min: 1e-8
  dt_max: 1e-3
Snapshots:
  basename: cold_collapse
  output_list_on: 1
  output_list: ./output_list.txt
Statistics:
  delta_time: 1e-2
SPH:
  resolution_eta: 1.2348
  CFL_condition: 0.1
  h_tolerance: 1e-4
  h_max: 0.5
  max_volume_change: 1.4
Gravity:
  eta: 0.025
  MAC: adaptive
  theta_cr: 0.7
  epsilon_fmm: 0.003
  max_physical_baryon_softening: 0.01
  comoving_baryon_softening: 0.01
InitialConditions:
  file_name: ./ic.hdf5
  periodic: 0
EOF
  fi
}

scheme_sets() {  # the arena's fixed scheme parameters (configs/schemes/<scheme>.yaml), as the pipeline
  $PY - "$REPO/configs/schemes/$1.yaml" <<'EOF'
import sys, yaml
def flat(prefix, node):
    for k, v in node.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from flat(key, v)
        else:
            yield key, ("true" if v is True else "false" if v is False else v)
print(" ".join(f"--set {k}={v}" for k, v in flat("", yaml.safe_load(open(sys.argv[1])) or {})))
EOF
}

run() {  # $1 code, $2 scene, $3 scheme, $4 N, then extra arguments for the binary
  local code=$1 scene=$2 scheme=$3 n=$4 dir="$RUNS/$2-$4/$1-$3${TAG:-}"
  shift 4
  rm -rf "$dir" && mkdir -p "$dir"
  (cd "$REPO" && $PY -m ics "$scene" --n "$n" --scheme "$scheme" --kernel wendland-c2 --eta 1.2348 \
     --out-ic "$dir/ic.hdf5" --out-params "$dir/arena_params.yml" > "$dir/ics.log")
  write_params "$scene" "$dir"
  local grav=()
  [ "$scene" = cold-collapse ] && grav=(--self-gravity)
  cd "$dir"
  if [ "$code" = swift ]; then
    # --limiter: SWIFT's time-step limiter (the arena's TimeIntegration.timestep_limiter: true)
    nice -n 19 "$SWIFT_ROOT/build-$(swift_name "$scheme")/swift" --hydro "${grav[@]}" --limiter \
      --threads=1 "$@" params.yml > run.log 2>&1 || echo "swift exit $?" >> run.log
  else
    # shellcheck disable=SC2046
    nice -n 19 "$ARENA" run params.yml --threads 1 "${grav[@]}" --set Scheme.name="$scheme" \
      --set Scheme.kernel=wendland-c2 --set TimeIntegration.timestep_limiter=true \
      $(scheme_sets "$scheme") "$@" > run.log 2>&1 || echo "arena exit $?" >> run.log
  fi
  tail -1 run.log
}

score() {  # $1 run dir, $2 scene
  cd "$REPO" && $PY - "$1" "$2" <<'EOF'
import glob, json, math, os, sys
import numpy as np, yaml
from analysis.snapshot import load_snapshot
from analysis.stress import _error_noh, read_statistics
run, scene = sys.argv[1], sys.argv[2]

def energy_rows():
    """(t, E_kin, E_therm, E_pot) from statistics.txt: SWIFT's columns 1, 13-15, or the arena's names."""
    text = open(os.path.join(run, "statistics.txt")).read()
    if "Global statistics file" in text:
        d = np.loadtxt(os.path.join(run, "statistics.txt"), ndmin=2)
        return d[:, 1], d[:, 13], d[:, 14], d[:, 15]
    s = read_statistics(os.path.join(run, "statistics.txt"))
    return s["time"], s["E_kin"], s["E_therm"], s["E_pot"]

t, ek, et, ep = energy_rows()
etot = ek + et + ep
drift = float(np.max(np.abs(etot - etot[0])) / (ek[0] + et[0] + abs(ep[0])))  # analysis/stress.py
out = {"t_last_stats": float(t[-1]), "energy_drift": drift, "E_pot0": float(ep[0])}
steps = None
if os.path.exists(os.path.join(run, "run_summary.json")):
    summary = json.load(open(os.path.join(run, "run_summary.json")))
    steps, out["status"] = summary.get("steps"), summary.get("status")
else:
    ts = sorted(glob.glob(os.path.join(run, "timesteps*.txt")))
    rows = [l.split() for l in open(ts[0]) if l.strip() and not l.startswith("#")] if ts else []
    steps = int(rows[-1][0]) if rows else None
out["steps"] = steps
snaps = {}
for f in glob.glob(os.path.join(run, "*_[0-9][0-9][0-9][0-9].hdf5")):
    s = load_snapshot(f)
    snaps[round(s.time, 6)] = s
out["snapshot_times"] = sorted(snaps)
last = snaps[max(snaps)]
if scene == "noh":
    check = yaml.safe_load(open("stress/noh.yaml"))["check"]
    out["noh_error"], out["noh_particles"] = _error_noh(last, check)
    out["noh_error_time"] = last.time
else:
    for when in sorted(snaps):
        s = snaps[when]
        d = s.offsets()
        r = np.sqrt((d**2).sum(1))
        vr = (d * s.velocities).sum(1) / r
        e = 0.5 * (s.velocities**2).sum(1) + s.internal_energies - 1.0 / r  # M = G = 1
        out[f"t={when:g}"] = {
            "r_max": float(r.max()), "v_r_at_r_max": float(vr[np.argmax(r)]), "v_r_max": float(vr.max()),
            "unbound_mass_fraction": float(s.masses[e > 0].sum() / s.masses.sum()),
            "n_at_h_max": int((s.smoothing_lengths >= 0.5 * (1 - 1e-6)).sum())}
print(json.dumps(out, indent=1))
EOF
}

case ${1:-} in
  run) shift; run "$@" ;;
  score) shift; score "$@" ;;
  *) sed -n 2,9p "$0"; exit 1 ;;
esac
