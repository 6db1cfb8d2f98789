#!/bin/bash
# Steps per second: 1 process × 1 thread, 1 process × 2 threads, 2 processes × 1 thread.
R=${R:-build/src/rsd/cli/rsd}   # run from the repository root
OUT=${OUT:-/tmp/rsd-distributed}; mkdir -p $OUT
DATA=${DATA:?the PointMass dataset (pm_a01.h5: rsd collect with configs/pointmass_cpu.toml)}; CFG=configs/pointmass_cpu.toml
BENCH="--set model.planner_d_model=256 --set model.critic_d_model=256 --set model.planner_heads=8 --set model.critic_heads=8 --set train.batch=256 --set train.steps=40 --set train.log_every=10 --set train.checkpoint_every=1000"
PM="--set train.steps=200 --set train.log_every=50 --set train.checkpoint_every=1000"
for round in 1 2; do
for shape in bench pm; do
  if [ $shape = bench ]; then S=$BENCH; else S=$PM; fi
  $R train --data $DATA --config $CFG --out $OUT/r_${shape}_1x1_$round $S --set train.threads=1 > $OUT/r_${shape}_1x1_$round.out 2>&1
  $R train --data $DATA --config $CFG --out $OUT/r_${shape}_1x2_$round $S --set train.threads=2 > $OUT/r_${shape}_1x2_$round.out 2>&1
  $R train --data $DATA --config $CFG --out $OUT/r_${shape}_2x1_$round $S --set train.threads=1 --nproc 2 > $OUT/r_${shape}_2x1_$round.out 2>&1
done; done
for f in $OUT/r_*_?; do echo "$f $(tail -n +3 $f/seed_0/train_log.csv | cut -d, -f5 | tr '\n' ' ') | $(grep -o 'processes; .*' $f.out)"; done
