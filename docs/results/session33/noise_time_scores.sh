#!/bin/bash
# Usage: docs/results/session33/noise_time_scores.sh RUN OUT [RSD]
# The guiding critic of RUN scores the three hand-drawn PointMass paths of critic_detour_pm/ (from
# (0.9, 0.9): straight across the disk, and round it either way) noised to each diffusion time t
# as guidance reads them (rsd plan --score --noise-time), 4 noise draws per time; summary.py
# prints the mean ± spread over the draws. Truth (critic_detour_pm/README): crossing CVaR_0.1 ≈
# −100, mean ≈ −30; detours ≈ −12 in both.
set -e
cd "$(dirname "$0")/../../.."
run=$1; out=$2; rsd=${3:-build/src/rsd/cli/rsd}
paths=docs/results/critic_detour_pm
mkdir -p "$out"
for t in 0.001 0.05 0.1 0.2 0.3 0.5 0.7 0.9; do
  for path in cross detour_down_left detour_left_down; do
    for draw in 1 2 3 4; do
      $rsd plan --run "$run" --score $paths/$path.csv --risk cvar:0.1 --noise-time $t --sample-seed $draw \
        --summary "$out/${path}_t${t}_draw$draw.json" > /dev/null
    done
  done
done
python3 docs/results/session33/summary.py "$out"
