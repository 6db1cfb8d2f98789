#!/usr/bin/env bash
# Paired timing of OpenBLAS kernel sets with one rsd binary: each round runs every workload once
# under the environment's OPENBLAS_CORETYPE (as set) and once with OPENBLAS_CORETYPE and
# OPENBLAS_L2_SIZE removed (OpenBLAS's own choice for this CPU). For measurement only: tests and
# CI keep the environment's setting.
#   scripts/bench-blas-kernels.sh RSD [ROUNDS]   → one line per run: setting, workload, JSON
set -euo pipefail
if [[ $# -lt 1 ]]; then
  echo "usage: $0 RSD_BINARY [ROUNDS]" >&2
  exit 2
fi
rsd=$1 rounds=${2:-3}
for r in $(seq "$rounds"); do
  for setting in environment auto; do
    run=("$rsd")
    [[ $setting == auto ]] && run=(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$rsd")
    echo "$setting sgemm $("${run[@]}" bench --what sgemm)"
    echo "$setting plan1 $("${run[@]}" bench --what plan --plans 1 --repeats 15)"
    echo "$setting train $("${run[@]}" bench --what train --repeats 5)"
    echo "$setting plan50 $("${run[@]}" bench --what plan --plans 50 --repeats 3 --warmup 1)"
    echo "$setting critic $("${run[@]}" bench --what critic --repeats 5)"
  done
done
