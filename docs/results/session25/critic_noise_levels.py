#!/usr/bin/env python3
"""How much the guiding critic knows at each noise level, on the data it learnt from.

Guidance climbs rho(critic(x_t, t)) at every denoising step, from pure noise (t = 1) to a clean
plan (t = t_min). This cuts M windows from the training data (the trainer's windows: H + 1
observations from a row, the episode's last state repeated past its end), noises them to each
time t with `rsd plan --score F --noise-time t`, and compares the critic's quantiles with each
window's known target: the discounted return-to-go from its first row (paper eq. 6, gamma from
the run). Per t: coverage error (mean |P(G <= z_i) - tau_i| over the N levels, as
`rsd eval --calibration`), Spearman of predicted CVaR_0.1 and of predicted mean against G, and
the realised CVaR_0.1 of G in the fifth of windows the critic rates worst against the rest.

  critic_noise_levels.py --rsd build/src/rsd/cli/rsd --run pm_rsd --seed 0 --data pm_a01.h5 --out DIR
"""
import argparse
import json
import os
import subprocess
import tomllib

import h5py
import numpy as np


def spearman(a, b):
    ra = np.argsort(np.argsort(a)).astype(float)
    rb = np.argsort(np.argsort(b)).astype(float)
    return float(np.corrcoef(ra, rb)[0, 1])


def cvar(x, alpha=0.1):
    x = np.sort(np.asarray(x))
    k = max(1, int(np.ceil(alpha * len(x))))
    return float(x[:k].mean())


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rsd", required=True)
    p.add_argument("--run", required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--data", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--windows", type=int, default=2000)
    p.add_argument("--times", default="0.001,0.05,0.1,0.2,0.4,0.6,0.8,1.0")
    # Windows start only at rows >= this one (session 34: the detours file's scripted episodes begin
    # at metadata/scripted_first_row = 11000, where crossings and detours sit side by side).
    p.add_argument("--first-row", type=int, default=0)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)

    config = tomllib.load(open(os.path.join(a.run, "config.toml"), "rb"))
    horizon = int(config["model"]["horizon"])
    gamma = float(config["model"]["gamma"])

    with h5py.File(a.data, "r") as f:
        obs = f["observations"][()]
        rew = f["rewards"][()].astype(np.float64)
        ends = (f["terminals"][()].astype(bool)) | (f["timeouts"][()].astype(bool))
    n = len(rew)
    ends[-1] = True
    episode_end = np.empty(n, dtype=np.int64)  # one past each row's episode's last row
    rtg = np.empty(n)
    nxt, g = n, 0.0
    for t in range(n - 1, -1, -1):
        if ends[t]:
            nxt, g = t + 1, 0.0
        g = rew[t] + gamma * g
        rtg[t] = g
        episode_end[t] = nxt

    rng = np.random.default_rng(12345)
    starts = np.sort(a.first_row + rng.choice(n - a.first_row, size=min(a.windows, n - a.first_row), replace=False))
    frames = np.minimum(starts[:, None] + np.arange(horizon + 1)[None, :], episode_end[starts][:, None] - 1)
    windows = obs[frames]  # [M, H+1, D]
    targets = rtg[starts]
    csv = os.path.join(a.out, "windows.csv")
    d = windows.shape[2]
    with open(csv, "w") as f:
        f.write("plan,frame," + ",".join(f"s{i}" for i in range(d)) + "\n")
        for p_i, w in enumerate(windows):
            for fr, s in enumerate(w):
                f.write(f"{p_i},{fr}," + ",".join(f"{v:.9g}" for v in s) + "\n")

    rows = []
    for t in [float(x) for x in a.times.split(",")]:
        scored = os.path.join(a.out, f"scored_t{t:g}.csv")
        subprocess.run([a.rsd, "plan", "--run", a.run, "--seed", str(a.seed), "--score", csv, "--risk", "cvar:0.1",
                        "--noise-time", str(t), "--sample-seed", "7", "--out", scored],
                       check=True, stdout=subprocess.DEVNULL)
        head = open(scored).readline().strip().split(",")
        qcols = [i for i, c in enumerate(head) if c.startswith("q")]
        fcol = head.index("frame")
        data = np.loadtxt(scored, delimiter=",", skiprows=1)
        q = data[data[:, fcol] == 0][:, qcols]  # [M, N], sorted by plan
        nq = q.shape[1]
        tau = (2 * np.arange(1, nq + 1) - 1) / (2 * nq)
        coverage = (targets[:, None] <= q).mean(0)
        pred_cvar = np.array([cvar(row) for row in q])
        pred_mean = q.mean(1)
        worst = np.argsort(pred_cvar)[: len(pred_cvar) // 5]
        rest = np.setdiff1d(np.arange(len(pred_cvar)), worst)
        rows.append({
            "t": t,
            "coverage_error": float(np.abs(coverage - tau).mean()),
            "spearman_cvar": spearman(pred_cvar, targets),
            "spearman_mean": spearman(pred_mean, targets),
            "predicted_cvar_pooled": cvar(q.ravel()),
            "realised_cvar": cvar(targets),
            "worst_fifth_realised_cvar": cvar(targets[worst]),
            "rest_realised_cvar": cvar(targets[rest]),
        })
        print(json.dumps(rows[-1]))
    summary = {"run": a.run, "seed": a.seed, "data": a.data, "first_row": a.first_row, "windows": int(len(starts)), "horizon": horizon,
               "gamma": gamma, "calibration_bound": 4 * float(np.sqrt(0.25 / len(starts))), "by_time": rows}
    json.dump(summary, open(os.path.join(a.out, "critic_noise_levels.json"), "w"), indent=2)


if __name__ == "__main__":
    main()
