#!/usr/bin/env python3
"""Tabulates critic_time_power_sweep.sh's folders (one per power p): for each diffusion time t, the
guiding critic's predicted CVaR_0.1 of the three hand-drawn PointMass paths (mean over the 4
noise draws; truth: crossing ~ -100, detours ~ -12) and, on 2,000 windows of the scripted
episodes, its coverage error and the Spearman of predicted CVaR_0.1 against the window's return.
Usage: sweep_summary.py DIR [DIR ...]   (each DIR named p<power>, holding paths/ and windows_*/)"""
import glob
import json
import os
import re
import statistics
import sys

PATHS = ["cross", "detour_down_left", "detour_left_down"]


def path_scores(folder):
    scores = {}
    for name in glob.glob(os.path.join(folder, "paths", "*_t*_draw*.json")):
        m = re.match(r"(.+)_t([0-9.]+)_draw\d+\.json", os.path.basename(name))
        scores.setdefault((float(m.group(2)), m.group(1)), []).append(json.load(open(name))["predicted_cvar_0.1"])
    return {k: statistics.mean(v) for k, v in scores.items()}


def windows(folder, which):
    d = json.load(open(os.path.join(folder, which, "critic_noise_levels.json")))
    return {r["t"]: r for r in d["by_time"]}


folders = sorted(sys.argv[1:], key=lambda f: float(os.path.basename(f.rstrip("/"))[1:]))
print("| p | t | crossing | round, down-left | round, left-down | crossing below both detours by | "
      "scripted windows: coverage error / Spearman |")
print("|---|---|---|---|---|---|---|")
for f in folders:
    p = os.path.basename(f.rstrip("/"))[1:]
    s, w = path_scores(f), windows(f, "windows_scripted")
    for t in (0.001, 0.05, 0.1, 0.2, 0.3, 0.5):
        c = [s.get((t, name)) for name in PATHS]
        if None in c:
            continue
        gap = min(c[1], c[2]) - c[0]
        r = w.get(t)
        wcell = f"{r['coverage_error']:.3f} / {r['spearman_cvar']:.2f}" if r else ""
        print(f"| {p} | {t:g} | {c[0]:.1f} | {c[1]:.1f} | {c[2]:.1f} | {gap:+.1f} | {wcell} |")
