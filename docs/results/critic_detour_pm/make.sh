#!/bin/bash
# Usage: docs/results/critic_detour_pm/make.sh [RESULTS [OUT]]
#   RESULTS: a PointMass suite's results folder (default results/pm_portable, from rsd suite run
#            configs/suites/pointmass_cpu.toml --out results/pm_portable)
#   OUT:     where the scores go (default docs/results/critic_detour_pm)
# Each trained critic of the suite's two RS-Diffuser rows scores three hand-drawn paths from
# (0.9, 0.9) to the goal at the action limit: straight across the disk (cross.csv), and round it
# either way (detour_*.csv). The paper row's scores come from its guiding critic at t_min, the
# ranked extra's from its clean ranking critic. Session 32 ran it on the detours suite too:
#   make.sh results/pm_detours docs/results/critic_detour_pm/detours_data
set -e
cd "$(dirname "$0")/../../.."  # the repository root
paths=docs/results/critic_detour_pm
results=${1:-results/pm_portable}
out=${2:-$paths}
mkdir -p "$out"
for row in rs-diffuser rs-diffuser-ranked; do
  for cell in "$results"/cells/pointmass-buffer/$row/s*; do
    s=$(basename "$cell")
    ls "$cell"/seed_*/checkpoints > /dev/null 2>&1 || continue
    for path in cross detour_down_left detour_left_down; do
      build/src/rsd/cli/rsd plan --run "$cell" --score $paths/$path.csv --risk cvar:0.1 --summary "$out/${row}_${s}_$path.json" > /dev/null
    done
  done
done
