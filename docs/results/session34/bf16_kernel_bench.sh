#!/bin/sh
# Session 34, issue #21: session 18's AVX512-BF16 product kernel (commit ab20998, reverted after
# it measured slower on an AMX Xeon) on this AMD Zen 5, where vdpbf16ps issues as fast as the FP32
# FMA (bf16_peak.cc). B = an rsd built from ab20998 (git worktree add DIR ab20998; cmake --build
# DIR/build --target rsd); FP32 tiles and BF16 alternate within each round, 1 thread. JSON lines to $1.
OUT=$1
B=${B:?set B to an rsd binary built from commit ab20998}
tag() { sed "s/^{/{\"round\": $round, /" >> $OUT; }
for round in 1 2 3; do
  for k in fused fused-bf16; do
    $B bench --what plan --plans 1 --threads 1 --repeats 10 --kernels $k | tag
    $B bench --what plan --plans 50 --threads 1 --repeats 2 --warmup 1 --kernels $k | tag
    $B bench --what plan --d-model 64 --heads 4 --plans 100 --threads 1 --repeats 3 --kernels $k | tag
  done
done
