#!/usr/bin/env bash
# usage: run-and-compare.sh SILODEM SCENE RANKS [CHECK] [RUN_ARGUMENT...]   (e.g. --set KEY=VALUE, every run)
# Runs SCENE on 1 rank and on RANKS ranks and compares the output files bit for bit (every snapshot by
# id, the whole series) and their XDMF files as text (the same grids; only the datasets' rank-dependent
# row order, which the XDMF does not spell out, differs). CHECK names an extra check of the RANKS-rank run's timing lines:
#   migrated   some particle moved to another rank
#   rebalanced the domains were repartitioned and the imbalance dropped below its peak
set -euo pipefail
silodem=$1 scene=$2 ranks=$3
shift 3
check=
if [[ $# -gt 0 && $1 != --* ]]; then check=$1; shift; fi
extra=("$@")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for n in 1 "$ranks"; do
  mkdir -p "$work/$n"
  (cd "$work/$n" && mpiexec -n "$n" --oversubscribe "$silodem" run "$here/$scene" --quiet --timings "${extra[@]}" > timings.txt)
done
/usr/bin/python3 "$here/../../tools/compare-runs" "$work/1/out.h5" "$work/$ranks/out.h5"
cmp "$work/1/out.xdmf" "$work/$ranks/out.xdmf" || { echo "the XDMF files differ on 1 and $ranks ranks"; exit 1; }
last=$(grep '^timing' "$work/$ranks/timings.txt" | tail -n 1)
echo "$ranks ranks: $last"
field() { sed -n "s/.* $1=\([0-9.]*\).*/\1/p" <<< "$last"; }
case "$check" in
  migrated)
    (( $(field migrations) > 0 )) || { echo "no particle migrated: the test did not cross a rank boundary"; exit 1; } ;;
  rebalanced)
    (( $(field rebalances) > 0 )) || { echo "no rebalancing happened"; exit 1; }
    /usr/bin/python3 -c "import sys; peak, now = $(field peak_imbalance), $(field imbalance); sys.exit(0 if peak > 1.1 and now < peak else 1)" \
      || { echo "the imbalance did not drop after rebalancing: $last"; exit 1; } ;;
esac
