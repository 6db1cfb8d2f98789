#!/bin/sh
# Session 27, issue #21: `rsd bench --what train` (the peer's shape: DiT d256, 2 blocks, batch 256)
# with the whole batch at once (--row-groups 1, the bench before 669370c) and in two row groups
# (the trainer's default), 1 and 2 threads, two alternated rounds; the suite paused. JSON lines to $1.
B=${B:-/work/main/build/src/rsd/cli/rsd}
for round in 1 2; do
  for th in 1 2; do
    for rg in 1 2; do
      $B bench --what train --threads $th --row-groups $rg --repeats 3 | sed "s/^{/{\"round\": $round, /" >> $1
    done
  done
done
