#!/bin/sh
# Session 35, issue #21: the fused planning path with FP32 products against BF16 products on
# AVX512-BF16 (`plan.products = "bf16"`, which picks vdpbf16ps on a CPU without AMX), one binary,
# alternated within each round, 1 thread. JSON lines to $1; RSD (default build/src/rsd/cli/rsd).
OUT=$1
RSD=${RSD:-build/src/rsd/cli/rsd}
tag() { sed "s/^{/{\"round\": $round, /" >> "$OUT"; }
for round in 1 2 3; do
  for p in fp32 bf16; do
    $RSD bench --what plan --plans 1 --threads 1 --repeats 10 --products $p | tag
    $RSD bench --what plan --plans 50 --threads 1 --repeats 2 --warmup 1 --products $p | tag
    $RSD bench --what plan --d-model 64 --heads 4 --plans 100 --threads 1 --repeats 3 --products $p | tag
  done
done
