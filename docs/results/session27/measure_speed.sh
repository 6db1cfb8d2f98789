#!/bin/sh
# Session 27, issue #21: session 23's speed workloads (../session23/measure_speed.sh: both peers and
# rsd, 1 and 2 threads, two alternated rounds) on an AMD EPYC Zen 2 (family 23 model 49; AVX2 +
# FMA, no AVX-512), nothing else running. JSON lines to $1.
#   CD   CleanDiffuser 05f17fc checked out;  PT2  a venv's python with PyTorch 2.5.1 (+ torchvision 0.20.1)
#   DATA the PointMass suite's dataset (the portable file; same arrays as session 23's pm_a01.h5)
here=$(dirname "$0")
CD=${CD:-/work/runs27/cd} PT2=${PT2:-/work/runs27/pt2/bin/python} \
DATA=${DATA:-/work/main/results/pm_portable/data/pointmass-buffer.h5} exec sh "$here/../session23/measure_speed.sh" "$1"
