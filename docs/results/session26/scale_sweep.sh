#!/bin/sh
# Guidance-scale diagnostic (#20): session 23's two RS-Diffuser seeds (pm_a01.h5, 10k steps, the paper's
# inference: one guided plan), cvar:0.1 and mean at w in {3, 10, 30, 100}, on validation episodes
# (--eval-seed 2000, not the protocol's 1000). One thread, one evaluation at a time.
B=${B:-/work/runs26/rsd-acea2a4}
SRC=${SRC:-/work/runs23/pm_rsd}
OUT=${OUT:-/work/runs26/scale}
EVAL_SEED=${EVAL_SEED:-2000}
for w in ${SCALES:-3 10 30 100}; do
  d=$OUT/es${EVAL_SEED}_w$w
  mkdir -p $d
  cp $SRC/config.toml $SRC/dataset.json $d/
  for s in seed_0 seed_1; do ln -sfn $SRC/$s $d/$s; done
  $B eval --run $d --env risky-pointmass --risk cvar:0.1,mean --scale $w --eval-seed $EVAL_SEED --no-reference \
      --threads 1 --jobs 1 > $d/eval.log 2>&1
  echo "w=$w"; grep -E "^(cvar|mean)" $d/eval.log
done
