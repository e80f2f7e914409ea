#!/usr/bin/env bash
# A pzt bench sweep as a Slurm job array (one shard per task) and the merge as a job that
# depends on the array (afterok). Needs sbatch; on a developer machine start a one-node Slurm
# with scripts/slurm_single_node.sh first.
# Usage: bash scripts/slurm_bench.sh N OUT [pzt bench options...]   (OUT on a shared file system)
# Env: PZT (default: build/pzt, made absolute), WAIT=1 to block until the merge is done.
set -euo pipefail
[ $# -ge 2 ] || { sed -n 2,7p "$0"; exit 2; }
shards=$1 out=$(realpath -m "$2"); shift 2
pzt=$(realpath "${PZT:-build/pzt}")
here=$(dirname "$(realpath "$0")")
mkdir -p "$out"
# Through the environment (--export=ALL): --export's own list is comma-separated, and the
# bench options hold commas.
array=$(SHARDS="$shards" OUT="$out" PZT="$pzt" BENCH_ARGS="$*" \
  sbatch --parsable --export=ALL --array="1-$shards" --chdir="$out" "$here/slurm/bench-array.sbatch")
echo "array job $array: $shards shards into $out/shard-*"
merge=$(sbatch --parsable --dependency="afterok:$array" --chdir="$out" ${WAIT:+--wait} \
  --job-name=pzt-bench-merge --output="$out/merge-%j.out" \
  --wrap="'$pzt' bench merge '$out'/shard-* --out '$out/all'")
echo "merge job $merge: $out/all (after the array succeeds)"
