#!/usr/bin/env bash
# A fleet of parts on Slurm: one array task per job file of jobs.txt, each
# reading and writing its own folder (run-one-job). Submit with as many
# tasks as jobs.txt lists:
#
#   sbatch --array=0-$(( $(grep -cv -e '^\s*$' -e '^\s*#' jobs.txt) - 1 )) \
#       examples/fleet/nde5d.sbatch jobs.txt
#
# Size each task from docs/scaling.md: about 0.3 GB per million triangles
# plus 1.5 GB per million grid points (with the certificate and coverage),
# and time to match; 2 cores plan a 10M-triangle part with a 10^6-point grid
# in about 20 s.
#SBATCH --job-name=nde5d
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=00:30:00
#SBATCH --output=nde5d-%A_%a.log
set -euo pipefail
export NDE5D_MAX_MEMORY=${NDE5D_MAX_MEMORY:-90%}  # refuse up front, not half way
exec "$(dirname "$(readlink -f "$0")")/run-one-job" "$@"
