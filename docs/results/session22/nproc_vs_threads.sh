#!/bin/sh
# 200 preset steps: 1 thread, 2 threads, 2 data-parallel processes of 1 thread (DATA=file, default session 22's)
B=${1:-/work/main/build/src/rsd/cli/rsd}
T=$(mktemp -d)
for round in 1 2; do
for mode in t1 t2 np2; do
  rm -rf $T/run
  case $mode in
    t1) extra="--set train.threads=1";;
    t2) extra="--set train.threads=2";;
    np2) extra="--set train.threads=1 --nproc 2";;
  esac
  s=$(date +%s.%N)
  $B train --data ${DATA:-/work/runs18/pm/pm_a01.h5} --config /work/main/configs/pointmass_cpu.toml --out $T/run \
      --set train.steps=200 $extra > $T/log 2>&1
  e=$(date +%s.%N)
  echo "round $round $mode: wall $(echo "$e - $s" | bc) s; $(grep -o 'steps 0→200 in [0-9.]*s' $T/log)"
done
done
rm -rf $T
