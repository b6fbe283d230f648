#!/usr/bin/env bash
# usage: picture.sh SILODEM SCENE
# Runs SCENE (which renders during the run) on 1, 2 and 3 ranks and requires every PNG to be the same
# bytes, and the output files (contacts included) to agree bit for bit; then renders the 1-rank output file with `silodem render` on 1, 2 and 3 ranks, with particles
# and with force lines, and requires the same again.
set -euo pipefail
silodem=$1 scene=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for n in 1 2 3; do
  mkdir -p "$work/$n"
  (cd "$work/$n" && mpiexec -n "$n" --oversubscribe "$silodem" run "$here/$scene" --quiet)
done
pictures=$(cd "$work/1" && find . -name '*.png' | sort)
count=$(wc -l <<< "$pictures")
(( count >= 5 )) || { echo "expected at least 5 pictures from the run, got $count: $pictures"; exit 1; }
for n in 2 3; do
  for p in $pictures; do
    cmp "$work/1/$p" "$work/$n/$p" || { echo "$p differs between 1 and $n ranks"; exit 1; }
  done
done
echo "run: $count pictures identical on 1, 2 and 3 ranks"
for n in 2 3; do /usr/bin/python3 "$here/../../tools/compare-runs" "$work/1/out.h5" "$work/$n/out.h5"; done
views=("--color speed --walls combined" "--camera front --projection parallel --no-particles --forces"
       "--color contacts --camera top --clip -0.03,-0.03,0,0.03,0.03,0.05")
for v in "${!views[@]}"; do
  for n in 1 2 3; do
    # shellcheck disable=SC2086
    mpiexec -n "$n" --oversubscribe "$silodem" render "$work/1/out.h5" --size 320x240 ${views[$v]} \
      -o "$work/file-$v-$n.png" --quiet
  done
  for n in 2 3; do
    cmp "$work/file-$v-1.png" "$work/file-$v-$n.png" || { echo "render '${views[$v]}' differs on $n ranks"; exit 1; }
  done
done
echo "render from the file: ${#views[@]} views identical on 1, 2 and 3 ranks"
