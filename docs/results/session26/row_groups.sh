#!/bin/sh
# 200 PointMass preset steps on pm_a01.h5: train.row_groups 1 (whole batch, halves side by side) and 2, at 1 and 2 threads.
B=${B:-build/src/rsd/cli/rsd}
T=$(mktemp -d)
for round in 1 2; do
for rg in 1 2; do
for th in 1 2; do
  rm -rf $T/run
  $B train --data ${DATA:?set DATA to the PointMass dataset, e.g. pm_a01.h5} --config configs/pointmass_cpu.toml --out $T/run \
     --set train.steps=200 --set train.threads=$th --set train.row_groups=$rg > $T/log 2>&1
  echo "round $round row_groups $rg threads $th: $(grep -o 'steps 0→200 in [0-9.]*s' $T/log) sha $(sha256sum $T/run/seed_0/checkpoints/00000200/model.pt 2>/dev/null | cut -c1-12)"
done; done; done
rm -rf $T
