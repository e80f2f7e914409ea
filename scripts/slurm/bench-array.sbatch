#!/bin/bash
# One shard of a pzt bench sweep per array task. Submit with
#   SHARDS=N OUT=DIR PZT=/path/to/pzt BENCH_ARGS="--tuners pso,pagmo:cmaes ..." \
#       sbatch --export=ALL --array=1-N scripts/slurm/bench-array.sbatch
# (scripts/slurm_bench.sh does this and the merge). Each task resumes on its own, so a failed
# task is resubmitted with --array=K.
#SBATCH --job-name=pzt-bench
#SBATCH --cpus-per-task=1
#SBATCH --output=pzt-bench-%A_%a.out
set -euo pipefail
: "${SHARDS:?SHARDS=N}" "${OUT:?OUT=DIR}" "${SLURM_ARRAY_TASK_ID:?submit with --array}"
# shellcheck disable=SC2086  # BENCH_ARGS is a word list on purpose
"${PZT:-pzt}" bench ${BENCH_ARGS:-} --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet --no-plots \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT/shard-$SLURM_ARRAY_TASK_ID"
