#!/usr/bin/env bash
# A fleet of parts on Slurm: one array task per job file of jobs.txt, each
# reading and writing its own folder (run-one-job). Submit with as many
# tasks as jobs.txt lists:
#
#   sbatch --array=0-$(( $(grep -cv -e '^\s*$' -e '^\s*#' jobs.txt) - 1 )) \
#       examples/fleet/nde5d.sbatch jobs.txt
#
# Size each task from docs/scaling.md: nde5d plan peaks at about 0.15 GB a
# million triangles plus 0.2-0.35 GB a million grid points (the 10M-triangle
# part with a 10^6-point grid: 1.7 GB, 14 s on 2 cores); --max-memory
# refuses a job over the task's share before any work.
#SBATCH --job-name=nde5d
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=nde5d-%A_%a.log
set -euo pipefail
export NDE5D_MAX_MEMORY=${NDE5D_MAX_MEMORY:-${SLURM_MEM_PER_NODE:+${SLURM_MEM_PER_NODE}MB}}  # the task's
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-2}}  # Open3D's (TBB reads the affinity)
exec "$(dirname "$(readlink -f "$0")")/run-one-job" "$@"
