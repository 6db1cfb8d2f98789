"""Where the PointMass suite's behaviour data went and what its own returns say about the disk.
Usage: .venv/bin/python docs/results/session31/data_coverage.py results/pm_portable/data/pointmass-buffer.h5
(the file `rsd suite run configs/suites/pointmass_cpu.toml` collects; needs h5py and numpy)."""
import sys
import h5py
import numpy as np

f = h5py.File(sys.argv[1], "r")
obs, rewards = f["observations"][:], f["rewards"][:]
ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
risky = f["infos/risky"][:].astype(bool)
centre = np.hypot(obs[:, 0] - 0.5, obs[:, 1] - 0.5)
print("rows", len(obs), "risky rows", int(risky.sum()), "of them within 0.05 of the centre", int((centre[risky] < 0.05).sum()))
grid, _, _ = np.histogram2d(obs[:, 0], obs[:, 1], bins=5, range=[[0, 1], [0, 1]])
print("rows per cell of a 5 x 5 grid (rows: x from 0, columns: y from 0):")
print(grid.astype(int))


def cvar(x, alpha=0.1):
    x = np.sort(x)
    return x[: max(1, int(np.ceil(alpha * len(x))))].mean()


starts = np.r_[0, ends[:-1] + 1]
far = []
for b, e in zip(starts, ends + 1):
    g = 0.0
    for i in range(e - 1, b - 1, -1):
        g = rewards[i] + 0.99 * g
    if obs[b, 0] + obs[b, 1] > 1.2:
        far.append((risky[b:e].any(), g))
far = np.array(far)
for label, entered in (("entered the disk", 1), ("did not", 0)):
    g = far[far[:, 0] == entered, 1]
    print(f"episodes starting far (x + y > 1.2) that {label}: {len(g)}, discounted return mean {g.mean():.1f}, CVaR_0.1 {cvar(g):.1f}")
