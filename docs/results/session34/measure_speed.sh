#!/bin/sh
# Session 34, issue #21: session 23's speed workloads (../session23/measure_speed.sh: both peers and
# rsd, 1 and 2 threads, two alternated rounds) on an AMD EPYC Zen 5 (family 26 model 2; AVX-512
# with AVX512-BF16 and VNNI, no AMX), nothing else running. JSON lines to $1.
#   CD   CleanDiffuser 05f17fc's cleandiffuser/ package;  PT2  a venv's python with PyTorch 2.5.1 (+ torchvision 0.20.1)
#   DATA the PointMass protocol's dataset (rsd collect --config configs/collect/pointmass_cpu.toml: the portable file)
here=$(dirname "$0")
CD=${CD:-/work/runs34/cd} PT2=${PT2:-/work/runs34/pt2/bin/python} \
DATA=${DATA:-/work/runs34/pm/pointmass-buffer.h5} exec sh "$here/../session23/measure_speed.sh" "$1"
