#!/bin/bash
# A sweep over ε and seeds as a Slurm job array: one array task per shard, each running every
# SHARDS-th point of the same sweep in the shared folder $OUT. Submit with
#   sbatch --array=0-3 scripts/sweep-slurm.sh
# and merge the finished points afterwards with
#   hmappo sweep --collect runs/sweep-paper
# A task that is killed or preempted resumes its point when resubmitted; finished points are
# skipped.
#SBATCH --job-name=hmappo-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=logs/sweep-%A_%a.log
set -euo pipefail
SHARDS=${SLURM_ARRAY_TASK_COUNT:-4}
OUT=${OUT:-runs/sweep-paper}
exec target/release/hmappo sweep \
  --config configs/paper.toml \
  --epsilon 0.01,0.02,0.05,0.1 \
  --seeds 1,2,3 \
  --algos hmappo \
  --out "$OUT" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}"
