"""Data windows of the scripted episodes that start far from the goal, as plan CSVs for rsd plan --score."""
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); out = sys.argv[2]
obs, rew = f["observations"][:], f["rewards"][:]
first = int(f["metadata"].attrs.get("scripted_first_row", 0)) if "metadata" in f else 0
ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
starts = np.r_[0, ends[:-1] + 1]
risky = f["infos/risky"][:].astype(bool)
groups = {"cross": [], "detour": [], "buffer_cross": [], "buffer_nocross": []}
rets = {k: [] for k in groups}
for b, e in zip(starts, ends + 1):
    if obs[b, 0] + obs[b, 1] < 1.5: continue
    g = 0.0
    for i in range(e - 1, b - 1, -1): g = rew[i] + 0.99 * g
    crossed = risky[b:e].sum() >= 3
    if b >= 11000:
        k = "cross" if crossed else ("detour" if risky[b:e].sum() == 0 else None)
    else:
        k = "buffer_cross" if crossed else ("buffer_nocross" if risky[b:e].sum() == 0 else None)
    if k is None: continue
    frames = [obs[min(b + h, e - 1)] for h in range(33)]
    groups[k].append(frames); rets[k].append(g)
for k, plans in groups.items():
    with open(f"{out}/{k}.csv", "w") as w:
        w.write("plan,frame,s0,s1,s2,s3\n")
        for p, frames in enumerate(plans):
            for h, s in enumerate(frames):
                w.write(f"{p},{h}," + ",".join(f"{v:.5f}" for v in s) + "\n")
    r = np.sort(np.array(rets[k]))
    if len(r): print(k, "episodes", len(r), "return mean %.1f" % r.mean(), "CVaR_0.1 %.1f" % r[: max(1, int(np.ceil(0.1 * len(r))))].mean(), "share with penalty %.2f" % np.mean(r < -45))
