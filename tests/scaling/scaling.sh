#!/usr/bin/env bash
# usage: scaling.sh SILODEM
# The two-rank scaling check: tests/scaling/dense-bed.toml (50,000 beads, 500 steps) on 1 and 2 ranks.
# Asserted, in counts that do not depend on the machine's noise (the `timing` line of the 2-rank run):
#   pair_balance, owned_balance   the largest rank's pair evaluations and owned particle-steps over the
#                                 mean: at most 1.05
#   ghosts_per_owned              at most 0.05 (the cut crosses the box's 25 x 20-site face: one layer of
#                                 link cells, about 500 ghosts for 25,000 owned, 0.02)
#   halo_messages_per_step        one per step to each neighbour rank and to no other: equal to
#                                 neighbour_ranks, which is 1
# Printed as figures, not asserted (they depend on the machine and its load): the 2-rank speedup and the
# share of the 2-rank run's time spent communicating (halo, reductions, waiting for the other rank).
set -euo pipefail
silodem=$1
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for n in 1 2; do
  mkdir -p "$work/$n"
  (cd "$work/$n" && mpiexec -n "$n" "$silodem" run "$here/dense-bed.toml" --quiet --timings > timings.txt)
done
/usr/bin/python3 - "$work/1/timings.txt" "$work/2/timings.txt" <<'PY'
import sys

def timing(path):
    lines = [l for l in open(path) if l.startswith("timing ")]
    assert len(lines) == 1, f"{path}: {len(lines)} timing lines, expected the one run stage's"
    return {k: float(v) for k, v in (f.split("=", 1) for f in lines[0].split()[1:])}

one, two = timing(sys.argv[1]), timing(sys.argv[2])
failures = []
def at_most(key, bound):
    if not two[key] <= bound:
        failures.append(f"{key} = {two[key]:g}, more than {bound:g}")
at_most("pair_balance", 1.05)
at_most("owned_balance", 1.05)
at_most("ghosts_per_owned", 0.05)
if two["neighbour_ranks"] != 1 or two["halo_messages_per_step"] != two["neighbour_ranks"]:
    failures.append(f"{two['halo_messages_per_step']:g} halo messages per step to {two['neighbour_ranks']:g} "
                    "neighbour ranks: expected one message per step to the one neighbour")
speedup = one["seconds"] / two["seconds"]
print(f"2 ranks, {int(two['particles'])} particles, {int(two['steps'])} steps: pair balance {two['pair_balance']:.4f}, "
      f"owned balance {two['owned_balance']:.4f}, ghosts per owned {two['ghosts_per_owned']:.4f}, "
      f"{two['halo_messages_per_step']:g} halo message(s) per step to {two['neighbour_ranks']:g} neighbour(s)")
print(f"measured (not asserted): 1 rank {one['seconds']:.2f} s, 2 ranks {two['seconds']:.2f} s, speedup {speedup:.2f}; "
      f"communication {two['comm_us'] / two['us_per_particle_step']:.1%} of the 2-rank time; "
      f"{one['us_per_particle_step']:.4f} and {two['us_per_particle_step'] * 2:.4f} core-us per particle-step")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
PY
