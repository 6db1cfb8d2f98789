#!/usr/bin/env bash
# The quickstart (`make demo`): Risky PointMass from an empty machine to a risk dial, at the CPU
# protocol — seed 0 of the `rs-diffuser-lowt-rms` row of configs/suites/pointmass_cpu.toml: the
# protocol's behaviour data (online SAC, CODAC's recipe, configs/collect/pointmass_cpu.toml), the
# `cpu` preset's 10,000 training steps with the guiding critic's noise levels drawn toward t_min
# (model.critic_time_power = 3) and one guided plan per decision with the guidance step normalised
# per plan (--guide-norm rms --scale 0.1), evaluated under cvar:0.1, mean and upper:0.1 on the
# suite's 100 episodes (--eval-seed 1000). Neither setting is the paper's (the suite's
# `rs-diffuser` row is); the same model is evaluated again with the paper's step (w = 10) into
# RUN/eval_paper_step/, so the two dials print side by side (docs/results/baselines_cpu.md,
# session 36). Prints the tables, the report's path and how long each stage took. Both cores:
# training takes them as intra-op threads, each evaluation runs two risks side by side. Rerunning
# reuses the dataset and the trained model.
set -euo pipefail
build=${1:-build}
rsd="$build/src/rsd/cli/rsd"
data=${RSD_DEMO_DATA:-data/pointmass.h5}
run=${RSD_DEMO_RUN:-runs/quickstart}
timings=()

stage() {
  local name=$1
  shift
  local start=$SECONDS
  echo "== $name"
  "$@"
  timings+=("$(printf '%-10s %5ds' "$name" $((SECONDS - start)))")
}

if [ ! -f "$data" ]; then
  stage collect "$rsd" collect --env risky-pointmass --config configs/collect/pointmass_cpu.toml --out "$data"
else
  echo "== collect: reusing $data"
fi
train_flags=()
if [ -f "$run/seed_0/checkpoints/latest" ]; then train_flags=(--resume); fi
stage train "$rsd" train --data "$data" --config configs/pointmass_cpu.toml --out "$run" --seeds 0 \
  --set model.critic_time_power=3 "${train_flags[@]}"
echo "== the dial: guidance step normalised per plan (rms, w = 0.1)"
stage eval "$rsd" eval --run "$run" --env risky-pointmass --risk cvar:0.1,mean,upper:0.1 --eval-seed 1000 --no-reference \
  --guide-norm rms --scale 0.1
echo "== the same model with the paper's guidance step (w = 10)"
stage eval-paper-step "$rsd" eval --run "$run" --env risky-pointmass --risk cvar:0.1,mean,upper:0.1 --eval-seed 1000 \
  --no-reference --guide-norm none --scale 10 --out "$run/eval_paper_step"

echo
echo "stage timings:"
printf '  %s\n' "${timings[@]}"
echo "full protocol (5 seeds, every method): $rsd suite run configs/suites/pointmass_cpu.toml --out results/pointmass_cpu --jobs 2"
