#!/bin/bash
# Weak scaling of silodem on a cluster: about 100,000 spheres per rank, the box stretched along x with
# the rank count. Submit with the node count you want, e.g.
#   sbatch --nodes=4 --ntasks-per-node=32 jobs/cluster/weak-scaling.slurm
# and compare the `timing` lines (us_per_particle_step, comm_us, imbalance) across node counts: with
# perfect weak scaling the seconds per stage stay constant.
#SBATCH --job-name=silodem-weak
#SBATCH --time=00:30:00
#SBATCH --exclusive
#SBATCH --output=silodem-weak-%j.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
ranks=${SLURM_NTASKS:?run this under sbatch}
a=0.0063
# 80 lattice columns of a per rank along x (80 x 50 x 25 spheres each).
xmax=$(awk -v n="$ranks" -v a="$a" 'BEGIN { printf "%.6f", 80 * a * n }')
xdomain=$(awk -v x="$xmax" 'BEGIN { printf "%.6f", x + 0.005 }')
scene=weak-scaling-$ranks.toml
sed -e "s/XMAX_DOMAIN/$xdomain/g" -e "s/XMAX/$xmax/g" jobs/cluster/weak-scaling.toml > "$scene"
build/silodem check "$scene"
# srun places one rank per task across the nodes; `mpirun -n $ranks` works too where srun is not set up
# for MPI.
srun build/silodem run "$scene" --quiet --timings
