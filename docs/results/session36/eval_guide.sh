#!/bin/bash
# Usage: docs/results/session36/eval_guide.sh CELLS OUT NORM W [EVAL_SEED] [RSD]
# Issue #20: a suite row's trained RS-Diffuser models (CELLS: the row's folder of cells, e.g.
# results/pm_portable/cells/pointmass-buffer/rs-diffuser-lowt, seeds s0…s4) evaluated again under
# another guidance step: NORM (none | rms) at scale W, the protocol's 100 episodes (eval seed 1000
# unless given), its three risks, single-threaded, into OUT/s<seed>/ — the run's own eval/ is left
# as it was. eval_guide.py OUT... tabulates them.
set -e
cd "$(dirname "$0")/../../.."
cells=$1; out=$2; norm=$3; w=$4; eval_seed=${5:-1000}; rsd=${6:-build/src/rsd/cli/rsd}
for cell in "$cells"/s*; do
  s=$(basename "$cell")
  [ -f "$out/$s/upper_0.1.json" ] && continue
  $rsd eval --run "$cell" --env risky-pointmass --episodes 100 --eval-seed "$eval_seed" --jobs 1 --threads 1 \
    --risk cvar:0.1,mean,upper:0.1 --no-reference --candidates 1 --guide-norm "$norm" --scale "$w" --out "$out/$s"
done
