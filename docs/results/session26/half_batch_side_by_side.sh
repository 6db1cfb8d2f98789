#!/bin/sh
# Does splitting a step's rows over the two cores pay? 200 preset steps:
# full batch on 1 thread, full batch on 2 threads (SideBySide), and two concurrent 1-thread runs of half the batch.
B=${B:-build/src/rsd/cli/rsd}
DATA=${DATA:?set DATA to the PointMass dataset}
T=$(mktemp -d)
run() { $B train --data $DATA --config configs/pointmass_cpu.toml --out $1 --set train.steps=200 $2 > $1.log 2>&1; }
for round in 1 2; do
  rm -rf $T/*; run $T/a "--set train.threads=1"; echo "round $round t1 b128: $(grep -o 'steps 0→200 in [0-9.]*s' $T/a.log)"
  rm -rf $T/*; run $T/a "--set train.threads=2"; echo "round $round t2 b128: $(grep -o 'steps 0→200 in [0-9.]*s' $T/a.log)"
  rm -rf $T/*; run $T/a "--set train.threads=1 --set train.batch=64" & run $T/b "--set train.threads=1 --set train.batch=64"; wait
  echo "round $round 2x t1 b64 concurrent: $(grep -o 'steps 0→200 in [0-9.]*s' $T/a.log) / $(grep -o 'steps 0→200 in [0-9.]*s' $T/b.log)"
  rm -rf $T/*; run $T/a "--set train.threads=1 --set train.batch=64"; echo "round $round t1 b64 alone: $(grep -o 'steps 0→200 in [0-9.]*s' $T/a.log)"
done
rm -rf $T
