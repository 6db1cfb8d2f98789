#!/bin/bash
# Usage: docs/results/session35/dial_plans.sh RUN OUT [RSD] [EXTRA_RISKS]
# Issue #20: does the risk measure change what guidance plans? RUN's planner, guided by its own
# critic at the run's scale, samples 256 plans from the start state (0.9, 0.9) of Risky PointMass
# under `none` (w = 0), `mean`, `cvar:0.1` and `upper:0.1`, the same sampling noise for every
# risk (--sample-seed 0), so plan i differs across risks only by guidance. No evaluation episode
# is used. dial_plans.py OUT... then prints, per risk: plans entering the disk, the critic's own
# CVaR_0.1 and mean of the plans, and how far each risk's plans moved from the `mean` ones.
set -e
cd "$(dirname "$0")/../../.."
run=$1; out=$2; rsd=${3:-build/src/rsd/cli/rsd}; extra=${4:-}  # e.g. "wang:-0.75 cvar:0.25"
mkdir -p "$out"
for risk in none mean cvar:0.1 upper:0.1 $extra; do
  $rsd plan --run "$run" --state 0.9,0.9,0.1,0.1 --risk $risk -n 256 --sample-seed 0 \
    --out "$out/${risk/:/_}.csv" --summary "$out/${risk/:/_}.json" > /dev/null
done
