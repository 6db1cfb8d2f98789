#!/bin/sh
# rsd eval of one PointMass preset seed, 100 episodes: one risk on 2 threads, one risk on 1 thread,
# and two risks side by side (--jobs 2, 1 thread each). RUN = a run folder with seed_0.
B=${B:-build/src/rsd/cli/rsd}
RUN=${RUN:?set RUN}
t() { s=$(date +%s.%N); "$@" > /tmp/evt.log 2>&1 || { tail -5 /tmp/evt.log; }; e=$(date +%s.%N); echo "$(echo "$e - $s" | bc)"; }
for round in 1 2; do
  echo "round $round cvar:0.1 threads 2: $(t $B eval --run $RUN --env risky-pointmass --risk cvar:0.1 --no-reference --threads 2 --jobs 1) s"
  echo "round $round cvar:0.1 threads 1: $(t $B eval --run $RUN --env risky-pointmass --risk cvar:0.1 --no-reference --threads 1 --jobs 1) s"
  echo "round $round cvar:0.1,mean jobs 2: $(t $B eval --run $RUN --env risky-pointmass --risk cvar:0.1,mean --no-reference --threads 1 --jobs 2) s"
  echo "round $round cvar:0.1,mean default: $(t $B eval --run $RUN --env risky-pointmass --risk cvar:0.1,mean --no-reference) s"
done
