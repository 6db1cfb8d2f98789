#!/bin/sh
# Session 35, issue #21: 200 training steps of the PointMass preset (configs/pointmass_cpu.toml, d 64)
# from scratch with FP32 and with BF16 training products, 1 and 2 threads, two rounds, on the
# protocol's dataset ($1; rsd collect --config configs/collect/pointmass_cpu.toml). JSON lines to $2.
DATA=$1; OUT=$2; RSD=${RSD:-build/src/rsd/cli/rsd}
T=$(mktemp -d)
for r in 1 2; do for p in fp32 bf16; do for th in 1 2; do
  rm -rf "$T/run"
  s=$($RSD train --data "$DATA" --config configs/pointmass_cpu.toml --out "$T/run" --set train.steps=200 \
      --set train.threads=$th --set train.products=$p 2>&1 | sed -n 's/.*steps 0→200 in \([0-9.]*\)s.*/\1/p')
  echo "{\"what\": \"pointmass_preset_200_steps\", \"round\": $r, \"products\": \"$p\", \"threads\": $th, \"seconds\": $s}" >> "$OUT"
done; done; done
rm -rf "$T"
