#!/bin/bash
# Baselines' steps per second at their PointMass presets: 1 process × 1 thread, 1 process × 2 threads,
# 2 processes × 1 thread (--nproc 2). 30 steps each; the first log row (steps 1–10, warm-up) is left out.
R=${R:-build/src/rsd/cli/rsd}   # run from the repository root
OUT=${OUT:-/tmp/rsd-distributed-baselines}; mkdir -p $OUT
DATA=${DATA:?the PointMass dataset (pm_a01.h5: rsd collect with configs/pointmass_cpu.toml)}
S="--set train.steps=30 --set train.log_every=10 --set train.checkpoint_every=1000"
for algo in cql codac oraac owcpg diffusion_ql udac; do
  CFG=configs/baselines/${algo}_pointmass_cpu.toml; A=${algo/_/-}
  $R train --algo $A --data $DATA --config $CFG --out $OUT/b_${algo}_1x1 $S --set train.threads=1 > $OUT/b_${algo}_1x1.out 2>&1
  $R train --algo $A --data $DATA --config $CFG --out $OUT/b_${algo}_1x2 $S --set train.threads=2 > $OUT/b_${algo}_1x2.out 2>&1
  $R train --algo $A --data $DATA --config $CFG --out $OUT/b_${algo}_2x1 $S --set train.threads=1 --nproc 2 > $OUT/b_${algo}_2x1.out 2>&1
done
for f in $OUT/b_*_?x?; do echo "$f $(tail -n +3 $f/seed_0/train_log.csv | awk -F, '{print $NF}' | tr '\n' ' ') | $(grep -o 'processes; .*' $f.out)"; done
