#!/bin/bash
# Data-parallel RS-Diffuser training on several machines with Slurm: one rsd process per task.
# Every node must see the same dataset file and the same run directory (a shared file system):
# rank 0 writes the run, and on --resume every rank reads its checkpoint.
#
#   sbatch --nodes=4 examples/slurm_train.sbatch data/hopper_medium.h5 runs/hopper_ddp
#SBATCH --job-name=rsd-train
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
set -euo pipefail
DATA=${1:?dataset}; OUT=${2:?run directory}
# Rank 0 hosts the rendezvous: the first node of the allocation.
MASTER_ADDR=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
MASTER_PORT=${MASTER_PORT:-29500}
# export GLOO_SOCKET_IFNAME=eth0   # the network interface to use, when the host name resolves to another
srun bash -c "rsd train --data '$DATA' --config configs/hopper_paper.toml --out '$OUT' --resume \
  --set train.threads=$SLURM_CPUS_PER_TASK \
  --world-size $SLURM_NTASKS --rank \$SLURM_PROCID --master-addr $MASTER_ADDR --master-port $MASTER_PORT \
  --dist-timeout 600"
