#!/usr/bin/env bash
# usage: restart.sh SILODEM SCENE [RUN_ARGUMENT...]   (e.g. --set KEY=VALUE, given to every run)
# A run stopped by a signal and restarted from its checkpoint must end with the same bits as an
# uninterrupted run, also on another rank count. Three interruptions: SIGTERM to a 1-rank run while
# the source pours (stage 2), restarted on 2 ranks; SIGTERM to a 1-rank run while the silo discharges
# (stage 4), restarted on 3 ranks; SIGUSR1 to mpirun's 2-rank run while it discharges, restarted on 1. The signal lands wherever the run is; the checkpoint
# says where, and the delay is adjusted until it lands in the wanted stage.
set -euo pipefail
silodem=$1 scene=$2
shift 2
extra=("$@")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
compare=$here/../../tools/compare-runs

mkdir "$work/whole"
start=$(date +%s.%N)
(cd "$work/whole" && "$silodem" run "$here/$scene" --quiet "${extra[@]}")
whole=$(/usr/bin/python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
echo "uninterrupted run: ${whole} s"

# Prints the checkpoint's stage (1-based; a source still pouring counts as stage 1.5 -> "pouring") and step.
where_stopped() {
  /usr/bin/python3 - "$1" <<'PY'
import sys, h5py
f = h5py.File(sys.argv[1])
done = f["source_done"][:]
pouring = len(done) > 0 and done[0] == 0
print(int(f.attrs["stage"]) + 1, "pouring" if pouring else "poured", f.attrs["step"])
PY
}

# interrupt LABEL SIGNAL RANKS RESTART_RANKS WANTED_STAGE WANTED_POUR FRACTION
interrupt() {
  local label=$1 signal=$2 ranks=$3 again=$4 wanted=$5 pour=$6 fraction=$7
  for attempt in 1 2 3 4 5 6; do
    rm -rf "$work/$label" && mkdir "$work/$label"
    local delay
    delay=$(/usr/bin/python3 -c "print(max(0.05, $fraction * $whole))")
    # One rank runs without mpiexec (SIGTERM straight to silodem); mpiexec forwards SIGUSR1 to its ranks.
    local launch=("$silodem")
    (( ranks > 1 )) && launch=(mpiexec -n "$ranks" --oversubscribe "$silodem")
    set +e
    (cd "$work/$label" && exec "${launch[@]}" run "$here/$scene" --quiet "${extra[@]}" 2> stderr.txt) &
    local pid=$!
    sleep "$delay"
    kill -"$signal" "$pid" 2>/dev/null
    wait "$pid"
    local status=$?
    set -e
    if ! grep -q "stopped by a signal" "$work/$label/stderr.txt"; then
      if [[ $status -eq 0 ]]; then
        echo "$label: attempt $attempt: the run ended before the signal; sooner"
        fraction=$(/usr/bin/python3 -c "print($fraction * 0.6)")
      else
        echo "$label: attempt $attempt: exit status $status, the signal came before the run; later"
        fraction=$(/usr/bin/python3 -c "print($fraction + 0.05)")
      fi
      continue
    fi
    (( ranks > 1 )) || [[ $status -eq 4 ]] || { echo "$label: exit status $status after a signal, not 4"; return 1; }
    read -r stage pouring step < <(where_stopped "$work/$label/out.checkpoint.h5")
    echo "$label: attempt $attempt: stopped in stage $stage ($pouring) at step $step, signal after $delay s"
    if (( stage < wanted )); then fraction=$(/usr/bin/python3 -c "print($fraction + 0.1)"); continue; fi
    if (( stage > wanted )) || [[ $pouring != "$pour" ]]; then
      fraction=$(/usr/bin/python3 -c "print($fraction * 0.7)"); continue
    fi
    (cd "$work/$label" && mpiexec -n "$again" --oversubscribe "$silodem" run "$here/$scene" --quiet "${extra[@]}" --restart out.checkpoint.h5)
    /usr/bin/python3 "$compare" "$work/whole/out.h5" "$work/$label/out.h5"
    # The XDMF rebuilt from the file on restart describes the same grids.
    cmp "$work/whole/out.xdmf" "$work/$label/out.xdmf" || { echo "$label: the XDMF files differ"; return 1; }
    return 0
  done
  echo "$label: could not stop the run where wanted (stage $wanted, source $pour)"
  return 1
}

interrupt mid-pour TERM 1 2 2 pouring 0.08
interrupt mid-discharge TERM 1 3 4 poured 0.75
interrupt mid-discharge-mpirun USR1 2 1 4 poured 0.75
