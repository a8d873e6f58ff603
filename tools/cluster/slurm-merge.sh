#!/usr/bin/env bash
# Joins the shard folders of slurm-sweep.sh into SWEEP_DIR/merged: the runs.csv and
# summary.json one machine flying every run would have written, byte for byte, and the plots.
# Refuses (and fails the job) if a shard is missing, unfinished or from another sweep.
#
#   sbatch --dependency=afterok:$jid tools/cluster/slurm-merge.sh
#SBATCH --job-name=firedrone-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=firedrone-sweep-merge-%j.log
set -euo pipefail

bin=${FIREDRONE_SITL:-firedrone-sitl}
dir=${SWEEP_DIR:-firedrone-sweep}

exec "$bin" sweep-merge "$dir"/shard-* --out "$dir/merged"
