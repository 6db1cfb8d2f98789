#!/bin/sh
# Session 27, issue #21: the speed table's workloads on an AMD EPYC (Zen 2, family 23 model 49; AVX2 + FMA, no AVX-512:
# no BF16 products), 1 and 2 threads, two alternated rounds, nothing else running.
# JSON lines to $1, each tagged with who/round.
#   peer-1.13  CleanDiffuser 05f17fc on Debian's PyTorch 1.13 (apt python3-torch)
#   peer-2.5   the same code on PyTorch 2.5.1 from PyPI (a venv; CPU execution), where installed
#   rsd        this checkout's build/src/rsd/cli/rsd
OUT=$1
B=${B:-/work/main/build/src/rsd/cli/rsd}
PEER=/work/shared/tools/peer_bench.py
CD=${CD:-/work/runs27/cd}
PT2=${PT2:-/work/runs27/pt2/bin/python}
DATA=${DATA:-/work/main/results/pm_portable/data/pointmass-buffer.h5}
T=$(mktemp -d)
tag() { sed "s/^{/{\"who\": \"$1\", \"round\": $round, /" >> $OUT; }
round=0; $B bench --what sgemm --threads 1 | tag rsd
for round in 1 2; do
  for th in 1 2; do
    for py in 1.13 2.5; do
      P=/usr/bin/python3; [ $py = 2.5 ] && P=$PT2
      [ -x "$P" ] || continue
      CD=$CD $P $PEER --obs-dim 4 --plans 1 --threads $th --reps 5 --what plan | tag peer-$py
      CD=$CD $P $PEER --obs-dim 4 --plans 50 --threads $th --reps 3 --what plan | tag peer-$py
      CD=$CD $P $PEER --obs-dim 4 --batch 256 --threads $th --reps 3 --what train | tag peer-$py
    done
    $B bench --what plan --plans 1 --threads $th --repeats 5 | tag rsd
    $B bench --what plan --plans 50 --threads $th --repeats 3 | tag rsd
    $B bench --what train --threads $th --repeats 3 | tag rsd
    # 200 steps of the PointMass preset (d 64 planner and critic, inverse dynamics), from scratch.
    rm -rf $T/run
    s=$($B train --data $DATA --config /work/main/configs/pointmass_cpu.toml --out $T/run --set train.steps=200 \
        --set train.threads=$th 2>&1 | sed -n 's/.*steps 0→200 in \([0-9.]*\)s.*/\1/p')
    echo "{\"what\": \"pointmass_preset_200_steps\", \"threads\": $th, \"seconds\": $s}" | tag rsd
  done
done
rm -rf $T
