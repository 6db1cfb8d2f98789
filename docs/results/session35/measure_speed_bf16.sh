#!/bin/sh
# Session 35, issue #21: both PyTorch peers and rsd with FP32 and with BF16 products (`--products
# bf16`: AVX512-BF16's vdpbf16ps on a CPU without AMX), 1 and 2 threads, alternated in each round.
#   WHAT=plan   (default) guided decisions, 1 and 50 plans      -> speed_bf16.jsonl
#   WHAT=train  the training step, batch 256, d 256              -> train_bf16.jsonl
# JSON lines to $1, tagged who/round/coretype (the OPENBLAS_CORETYPE in force, "own" when unset).
# Run it once as is and once under `env -u OPENBLAS_CORETYPE` to see both OpenBLAS kernel sets.
#   CD   CleanDiffuser 05f17fc's cleandiffuser/ package;  PT2  a venv's python with PyTorch 2.5.1
OUT=$1
WHAT=${WHAT:-plan}
ROUNDS=${ROUNDS:-2}
B=${B:-/work/main/build/src/rsd/cli/rsd}
PEER=/work/shared/tools/peer_bench.py
CD=${CD:-/work/runs34/cd}
PT2=${PT2:-/work/runs34/pt2/bin/python}
core=${OPENBLAS_CORETYPE:-own}
tag() { sed "s/^{/{\"who\": \"$1\", \"round\": $round, \"coretype\": \"$core\", /" >> "$OUT"; }
peer() {  # peer ARGS...: both peers, where installed
  for py in 1.13 2.5; do
    P=/usr/bin/python3; [ $py = 2.5 ] && P=$PT2
    [ -x "$P" ] && CD=$CD $P $PEER --obs-dim 4 --threads $th "$@" | tag peer-$py
  done
}
round=0; [ "$WHAT" = plan ] && $B bench --what sgemm --threads 1 | tag rsd
for round in $(seq 1 "$ROUNDS"); do
  for th in 1 2; do
    if [ "$WHAT" = plan ]; then
      peer --plans 1 --reps 5 --what plan
      peer --plans 50 --reps 3 --what plan
      for p in fp32 bf16; do
        $B bench --what plan --plans 1 --threads $th --repeats 5 --products $p | tag rsd-$p
        $B bench --what plan --plans 50 --threads $th --repeats 3 --products $p | tag rsd-$p
      done
    else
      peer --batch 256 --reps 3 --what train
      for p in fp32 bf16; do $B bench --what train --threads $th --repeats 3 --products $p | tag rsd-$p; done
    fi
  done
done
