#!/bin/bash
# The million-sphere silo on a cluster, in as many submissions as it takes: Slurm sends SIGUSR1 to the
# ranks 5 minutes before the time limit (--signal), silodem writes a checkpoint and exits with status 4,
# and this script resubmits itself; the next submission restarts from the checkpoint (on any node count)
# and continues bit for bit. Submit from the repository's root:
#   sbatch --nodes=2 --ntasks-per-node=64 jobs/cluster/silo-1m.slurm
# Remove out/silo-1m.* to start again from the beginning.
#SBATCH --job-name=silodem-silo-1m
#SBATCH --time=01:00:00
#SBATCH --signal=USR1@300
#SBATCH --output=silodem-silo-1m-%j.log
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
scene=${SCENE:-jobs/cluster/silo-1m.toml}
checkpoint=${CHECKPOINT:-out/silo-1m.checkpoint.h5}
restart=()
# A checkpoint left by a finished run restarts into nothing to do; one left by a signal continues.
[[ -f $checkpoint ]] && restart=(--restart "$checkpoint")
build/silodem check "$scene" || exit 2
# srun starts one rank per task across the nodes (`mpirun` works too where srun does not launch MPI);
# SIGUSR1 from --signal reaches every rank of the job step.
srun build/silodem run "$scene" --quiet --timings "${restart[@]}"
status=$?
case $status in
  0) echo "silo-1m: the timeline of $scene is done" ;;
  4) echo "silo-1m: checkpointed before the time limit; resubmitting"
     sbatch "$0" ;;
  *) echo "silo-1m: silodem failed with status $status (see above); not resubmitting" ;;
esac
exit "$status"
