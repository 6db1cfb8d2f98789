#!/usr/bin/env bash
# Fuzz every reader of outside input (issue #17 part 3): builds the libFuzzer harnesses in
# build-fuzz with clang (coverage + ASan + UBSan), then runs each for FUZZ_SECONDS (default 600)
# from the seeds in fuzz/corpus/NAME. Findings (crash-*, leak-*, timeout-*, oom-*) land in
# fuzz/findings/NAME; after fixing one, move it to fuzz/regressions/NAME, where the fast suite
# replays it on every run. Prints executions and findings per harness.
#   scripts/fuzz.sh                       # all harnesses, 10 minutes each, two at a time
#   FUZZ_SECONDS=60 scripts/fuzz.sh fuzz_csv
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${FUZZ_SECONDS:-600}
JOBS=${FUZZ_JOBS:-$(nproc)}
HARNESSES=("$@")
[ ${#HARNESSES[@]} -gt 0 ] || HARNESSES=(fuzz_risk_spec fuzz_config fuzz_csv fuzz_dataset fuzz_relabel fuzz_model_file)
command -v clang++ > /dev/null || { echo "fuzz: clang++ is needed (apt-get install clang)"; exit 1; }

CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSD_FUZZ=ON \
  -DRSD_BUILD_TESTS=OFF -DRSD_BUILD_BENCH=OFF > /dev/null
cmake --build build-fuzz -j "$JOBS" --target "${HARNESSES[@]}"

export RSD_FUZZ_CHECKPOINT="$PWD/fuzz/corpus/checkpoint"
# LibTorch and OpenBLAS keep some allocations until exit; leaks are checked by make test-asan.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
run_one() {
  local name=$1 work="build-fuzz/corpus/$1" out="fuzz/findings/$1"
  mkdir -p "$work" "$out"
  cp -n fuzz/corpus/"$name"/* "$work"/ 2> /dev/null || true
  build-fuzz/fuzz/"$name" "$work" fuzz/corpus/"$name" -max_total_time="$SECONDS_EACH" -timeout=20 -rss_limit_mb=2560 \
    -max_len=4096 -artifact_prefix="$out/" -print_final_stats=1 > "build-fuzz/$name.log" 2>&1 || true
  local execs findings
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/$name.log" | grep -o '[0-9]*$' || echo "?")
  findings=$(find "$out" -type f | wc -l)
  echo "$name: ${execs} executions in ${SECONDS_EACH}s, ${findings} finding(s) in $out"
}
running=0
for name in "${HARNESSES[@]}"; do
  run_one "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
done
wait
