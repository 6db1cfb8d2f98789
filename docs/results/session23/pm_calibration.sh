#!/bin/sh
# Session 23, issue #20: the PointMass protocol row's critic, checked against what happened.
# pm_a01.h5 re-collected with its recipe on this machine (AMD EPYC); seeds 0 and 1 of the preset
# side by side (one thread each), then the protocol's evaluation with --calibration.
set -e
B=${B:-/work/runs23/rsd-s23a}
W=/work/runs23
cd $W/pm
[ -f pm_a01.h5 ] || $B collect --env risky-pointmass --out pm_a01.h5 --set sac.initial_alpha=0.1
$B train --data $W/pm/pm_a01.h5 --config /work/main/configs/pointmass_cpu.toml --out $W/pm_rsd --seeds 0,1 --jobs 2 > $W/pm_train.log 2>&1
$B eval --run $W/pm_rsd --env risky-pointmass --risk cvar:0.1,mean,upper:0.1 --eval-seed 1000 --calibration > $W/pm_eval.log 2>&1
