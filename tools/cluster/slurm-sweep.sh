#!/usr/bin/env bash
# One shard of a sweep per Slurm array task: every task runs the same binary with
# --shard $INDEX/$COUNT, and slurm-merge.sh joins the shard folders afterwards.
#
#   jid=$(sbatch --parsable --array=0-15 tools/cluster/slurm-sweep.sh)
#   sbatch --dependency=afterok:$jid tools/cluster/slurm-merge.sh
#
# The sweep is set by environment variables (sbatch passes the submitting shell's on):
#   FIREDRONE_SITL  the binary (default: firedrone-sitl on PATH)
#   SWEEP_SCENARIO  a shipped scenario name or a file every node can read (paper-wind)
#   SWEEP_RUNS      runs in the whole sweep, not per task (10000)
#   SWEEP_SEED      the sweep seed (1)
#   SWEEP_VARY      NAME=DIST entries separated by spaces
#   SWEEP_DIR       a folder on a shared file system; shard I writes SWEEP_DIR/shard-I
# Each task uses the cores Slurm gives it (--cpus-per-task). Any number of tasks works; the
# merged result is the same bytes for every number of tasks.
#SBATCH --job-name=firedrone-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=firedrone-sweep-%A_%a.log
set -euo pipefail

bin=${FIREDRONE_SITL:-firedrone-sitl}
scenario=${SWEEP_SCENARIO:-paper-wind}
runs=${SWEEP_RUNS:-10000}
seed=${SWEEP_SEED:-1}
vary=${SWEEP_VARY-SIM_WIND_SPD=values:0,4,8,12 SIM_WIND_TURB=values:1}
dir=${SWEEP_DIR:-firedrone-sweep}

task=${SLURM_ARRAY_TASK_ID:?not in a Slurm array task: submit with sbatch --array=0-N}
count=${SLURM_ARRAY_TASK_COUNT:?not in a Slurm array task: submit with sbatch --array=0-N}
# Array indices need not start at 0 (--array=1-16): shards do.
index=$((task - ${SLURM_ARRAY_TASK_MIN:-0}))

args=()
for v in $vary; do args+=(--vary "$v"); done
mkdir -p "$dir"
exec "$bin" sweep "$scenario" --runs "$runs" --seed "$seed" "${args[@]}" \
    --shard "$index/$count" --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$dir/shard-$index"
