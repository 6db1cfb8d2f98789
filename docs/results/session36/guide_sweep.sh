#!/bin/bash
# Usage: docs/results/session36/guide_sweep.sh RUN OUT NORM "W ..." [RSD]
# Issue #20: the guidance step per risk, on plans alone (no evaluation episode). RUN's planner,
# guided by its own critic, samples 256 plans from the start state (0.9, 0.9) of Risky PointMass
# under `mean`, `cvar:0.1` and `upper:0.1` at each guidance scale W, with guidance step NORM
# (`none`: the paper's gradient; `rms`: each plan's gradient over its RMS) and the same sampling
# noise for every risk and scale (--sample-seed 0). guide_sweep.py OUT... summarises.
set -e
cd "$(dirname "$0")/../../.."
run=$1; out=$2; norm=$3; scales=$4; rsd=${5:-build/src/rsd/cli/rsd}
mkdir -p "$out"
for w in $scales; do
  for risk in mean cvar:0.1 upper:0.1; do
    f="$out/${norm}_w${w}_${risk/:/_}"
    $rsd plan --run "$run" --state 0.9,0.9,0.1,0.1 --risk $risk --scale $w --guide-norm $norm -n 256 \
      --sample-seed 0 --out "$f.csv" --summary "$f.json" > /dev/null
  done
done
