#!/usr/bin/env bash
# A sweep split into N shards run by GNU parallel (or xargs -P without it) on the cores of
# this machine, then merged; the merge refuses missing, repeated or foreign shards.
# Usage: bash scripts/parallel_bench.sh N OUT [pzt bench options...]
#   e.g. bash scripts/parallel_bench.sh 8 sweep --tuners pso,pagmo:cmaes --seeds 10 --budget 400
# Env: PZT (default build/pzt). Over several hosts with GNU parallel: PARALLEL_HOSTS="4/host1,4/host2"
# (the same pzt on each, OUT on a shared file system).
set -euo pipefail
[ $# -ge 2 ] || { sed -n 2,8p "$0"; exit 2; }
shards=$1 out=$2; shift 2
pzt=${PZT:-build/pzt}
mkdir -p "$out"
if command -v parallel >/dev/null; then
  parallel --halt now,fail=1 -j "$shards" ${PARALLEL_HOSTS:+-S "$PARALLEL_HOSTS"} \
    "$pzt" bench "$@" --jobs 1 --quiet --no-plots --shard {}/"$shards" --out "$out/shard-{}" \
    ::: $(seq "$shards")
else
  seq "$shards" | xargs -P "$shards" -I K \
    "$pzt" bench "$@" --jobs 1 --quiet --no-plots --shard K/"$shards" --out "$out/shard-K"
fi
"$pzt" bench merge "$out"/shard-* --out "$out/all"
