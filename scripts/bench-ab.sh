#!/usr/bin/env bash
# Paired before/after timing of two rsd binaries: on this machine timings drift by ±10 % between
# minutes, so the two alternate within each round and a comparison reads medians over rounds.
#   scripts/bench-ab.sh OLD_RSD NEW_RSD [ROUNDS]   → one line per run: binary, workload, JSON
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 OLD_RSD NEW_RSD [ROUNDS]   (two rsd binaries to compare)" >&2
  exit 2
fi
old=$1 new=$2 rounds=${3:-5}
for r in $(seq "$rounds"); do
  for b in "$old" "$new"; do
    echo "$b plan1 $("$b" bench --what plan --plans 1 --repeats 15)"
    echo "$b train $("$b" bench --what train --repeats 5)"
  done
done
for r in 1 2; do
  for b in "$old" "$new"; do
    echo "$b plan50 $("$b" bench --what plan --plans 50 --repeats 3 --warmup 1)"
    echo "$b critic $("$b" bench --what critic --repeats 5)"
  done
done
