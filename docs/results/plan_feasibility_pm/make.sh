#!/bin/bash
# Usage: docs/results/plan_feasibility_pm/make.sh s1 s2 s3 (after rsd suite run configs/suites/pointmass_cpu.toml
# --out results/pm_portable). rsd plan --summary for the PointMass suite's RS-Diffuser paper-row seeds: 64 plans per start
# state, per guidance scale and risk, against the training data's largest one-step change.
set -e
cd "$(dirname "$0")/../../.."  # the repository root
out=docs/results/plan_feasibility_pm
for s in "$@"; do
  run=results/pm_portable/cells/pointmass-buffer/rs-diffuser/$s
  for st in 0.9,0.9,0,0 0.9,0.5,0,0 0.5,0.9,0,0; do
    tag=$(echo $st | cut -d, -f1-2 | tr -d . | tr , _)
    build/src/rsd/cli/rsd plan --run $run --state $st --risk none -n 64 --data results/pm_portable/data/pointmass-buffer.h5 --summary $out/${s}_${tag}_none.json > /dev/null
    for risk in cvar:0.1 mean; do
      for w in 3 10 30; do
        build/src/rsd/cli/rsd plan --run $run --state $st --risk $risk --scale $w -n 64 --data results/pm_portable/data/pointmass-buffer.h5 --summary $out/${s}_${tag}_${risk/:/_}_w$w.json > /dev/null
      done
    done
  done
done
