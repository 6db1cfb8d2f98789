#!/bin/bash
# Usage: docs/results/session34/critic_time_power_sweep.sh DATA OUT P [SEED] [RSD]
# Issue #20: trains RS-Diffuser's PointMass preset as the paper row (model.ranking_critic=none) with
# the guiding critic's diffusion times t = t_min + (1 − t_min)·u^P, one thread, and measures that
# critic without touching an evaluation episode:
#   windows_all/       session25/critic_noise_levels.py on 2,000 windows of the whole file
#   windows_scripted/  the same on 2,000 windows that start in the scripted episodes (row 11,000 on:
#                      crossings and detours side by side)
#   paths/             session33/noise_time_scores.sh: the three hand-drawn paths from (0.9, 0.9)
# P is chosen from these, never from rsd eval.
set -e
cd "$(dirname "$0")/../../.."
data=$1; out=$2; p=$3; seed=${4:-0}; rsd=${5:-build/src/rsd/cli/rsd}
py=.venv/bin/python
run=$out/run
mkdir -p "$out"
$rsd train --data "$data" --config configs/pointmass_cpu.toml --out "$run" --seeds "$seed" \
  --set model.ranking_critic=none --set model.critic_time_power=$p --set train.threads=1 > "$out/train.log" 2>&1
times=0.001,0.05,0.1,0.2,0.3,0.5,0.7,1.0
$py docs/results/session25/critic_noise_levels.py --rsd $rsd --run $run --seed $seed --data "$data" \
  --out $out/windows_all --times $times > /dev/null
$py docs/results/session25/critic_noise_levels.py --rsd $rsd --run $run --seed $seed --data "$data" \
  --out $out/windows_scripted --times $times --first-row 11000 > /dev/null
rm -f $out/windows_*/windows.csv $out/windows_*/scored_t*.csv
bash docs/results/session33/noise_time_scores.sh $run/seed_$seed $out/paths $rsd > $out/paths.txt
