#!/bin/bash
# Usage: docs/results/session32/score_windows.sh [RESULTS]   (default results/pm_detours, from
#   rsd suite run configs/suites/pointmass_detours_cpu.toml --out results/pm_detours --methods rs-diffuser)
# The data's own windows, scored by each trained guiding critic: extract.py cuts the 33-frame windows
# that open the episodes starting far from the goal (x + y ≥ 1.5) — scripted straight crossings
# (cross), scripted detours (detour), and the SAC buffer's episodes that cross or stay out
# (buffer_*), printing each group's realised discounted returns — and rsd plan --score gives the
# critic's CVaR_0.1 and mean of the same windows (data_windows/s<seed>_<group>.json).
set -e
cd "$(dirname "$0")/../../.."
results=${1:-results/pm_detours}
here=docs/results/session32/data_windows
.venv/bin/python docs/results/session32/extract.py "$results/data/pointmass-buffer.h5" $here
for cell in "$results"/cells/pointmass-buffer/rs-diffuser/s*; do
  s=$(basename "$cell")
  ls "$cell"/seed_*/checkpoints > /dev/null 2>&1 || continue
  for group in cross detour buffer_cross buffer_nocross; do
    build/src/rsd/cli/rsd plan --run "$cell" --score $here/$group.csv --risk cvar:0.1 --summary $here/${s}_$group.json > /dev/null
  done
done
