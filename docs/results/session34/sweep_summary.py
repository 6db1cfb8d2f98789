#!/usr/bin/env python3
"""Tabulates critic_time_power_sweep.sh's folders (one per power p): for each diffusion time t, the
guiding critic's predicted CVaR_0.1 of the three hand-drawn PointMass paths (mean over the 4
noise draws; truth: crossing ~ -100, detours ~ -12) and, on 2,000 windows of the scripted
episodes, its coverage error and the Spearman of predicted CVaR_0.1 against the window's return.
Usage: sweep_summary.py DIR [DIR ...]   (each DIR named p<power>, holding paths/ and windows_*/)"""
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "session33"))
from summary import PATHS, read_scores  # noqa: E402  (session 33's reader of noise_time_scores.sh's files)


def path_scores(folder):
    """(t, path) -> predicted CVaR_0.1, the mean over the noise draws."""
    return {k: statistics.mean(c for c, _ in v) for k, v in read_scores(os.path.join(folder, "paths")).items()}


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
