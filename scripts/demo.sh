#!/usr/bin/env bash
# The quickstart (`make demo`): Risky PointMass from an empty machine to the paper's table row.
# Collects the behaviour data (online SAC, CODAC's recipe), trains the `cpu` preset of RS-Diffuser,
# evaluates it under cvar:0.1, mean and upper:0.1 (100 episodes), prints the table and the report's
# path, and how long each stage took. Rerunning reuses the dataset and the trained model.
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
  stage collect "$rsd" collect --env risky-pointmass --out "$data"
else
  echo "== collect: reusing $data"
fi
train_flags=()
if [ -f "$run/seed_0/checkpoints/latest" ]; then train_flags=(--resume); fi
# Both cores: two data-parallel processes train the one model 1.5-1.9x faster than one process on
# 2 cores, where LibTorch's intra-op threads are slower than one (docs/DISTRIBUTED.md).
if [ "$(nproc)" -ge 2 ]; then train_flags+=(--nproc 2); fi
stage train "$rsd" train --data "$data" --config configs/pointmass_cpu.toml --out "$run" --seeds 0 "${train_flags[@]}"
stage eval "$rsd" eval --run "$run" --env risky-pointmass --risk cvar:0.1,mean,upper:0.1 --no-reference

echo
echo "stage timings:"
printf '  %s\n' "${timings[@]}"
echo "full protocol (5 seeds): $rsd train --data $data --config configs/pointmass_cpu.toml --out runs/pm --seeds 0,1,2,3,4"
