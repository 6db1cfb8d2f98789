#!/bin/sh
# Session 35, issue #21: the training step (batch 256, d 256) of both PyTorch peers and of rsd
# with FP32 and with BF16 products (`--products bf16`: AVX512-BF16 on a CPU without AMX), 1 and
# 2 threads, alternated in each round. JSON lines to $1, tagged as measure_speed_bf16.sh tags them.
OUT=$1
ROUNDS=${ROUNDS:-2}
B=${B:-/work/main/build/src/rsd/cli/rsd}
PEER=/work/shared/tools/peer_bench.py
CD=${CD:-/work/runs34/cd}
PT2=${PT2:-/work/runs34/pt2/bin/python}
core=${OPENBLAS_CORETYPE:-own}
tag() { sed "s/^{/{\"who\": \"$1\", \"round\": $round, \"coretype\": \"$core\", /" >> "$OUT"; }
for round in $(seq 1 "$ROUNDS"); do
  for th in 1 2; do
    for py in 1.13 2.5; do
      P=/usr/bin/python3; [ $py = 2.5 ] && P=$PT2
      [ -x "$P" ] || continue
      CD=$CD $P $PEER --obs-dim 4 --batch 256 --threads $th --reps 3 --what train | tag peer-$py
    done
    for p in fp32 bf16; do
      $B bench --what train --threads $th --repeats 3 --products $p | tag rsd-$p
    done
  done
done
