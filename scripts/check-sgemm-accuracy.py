#!/usr/bin/env python3
"""Largest float32 matrix-product error of the BLAS numpy uses, at the DiT's shapes, relative to
sum |a||b| (a float64 product is the reference). Run it under each OPENBLAS_CORETYPE to compare
kernel sets; both of this machine's gave 2.9e-7 (docs/results/speed_cpu.md)."""
import numpy as np

rng = np.random.default_rng(0)
# (rows, inner, cols): one plan's 33 frames, 50 plans, a batch of 256 plans, the 1024³ bench.
SHAPES = [(33, 256, 768), (33, 256, 1024), (33, 1024, 256), (1650, 256, 768), (8448, 256, 1024),
          (8448, 1024, 256), (256, 8448, 1024), (1024, 1024, 1024), (33, 33, 32), (7, 5, 3), (1, 256, 1536)]
worst = 0.0
for m, k, n in SHAPES:
    for transpose_a in (False, True):
        for transpose_b in (False, True):
            a = rng.standard_normal((k, m) if transpose_a else (m, k)).astype(np.float32)
            b = rng.standard_normal((n, k) if transpose_b else (k, n)).astype(np.float32)
            a = a.T if transpose_a else a
            b = b.T if transpose_b else b
            error = np.abs(a @ b - a.astype(np.float64) @ b.astype(np.float64)).max()
            scale = (np.abs(a).astype(np.float64) @ np.abs(b).astype(np.float64)).max()
            worst = max(worst, error / scale)
            if error / scale > 1e-5:
                print(f"WRONG: {m}x{k}x{n} transpose_a={transpose_a} transpose_b={transpose_b}: {error / scale:.2e}")
print(f"worst relative error {worst:.2e}")
