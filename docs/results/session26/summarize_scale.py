#!/usr/bin/env python3
"""Markdown table of the guidance-scale diagnostic: one row per (scale, risk), mean ± std over seeds.

    python3 docs/results/session26/summarize_scale.py docs/results/session26/scale_sweep
"""
import glob
import json
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "scale_sweep")
rows = []
for path in glob.glob(os.path.join(root, "es*_w*", "*.json")):
    d = json.load(open(path))
    w = float(re.search(r"_w([0-9.]+)", path).group(1))
    rows.append((w, d["risk"], d["eval_seed"], d["aggregate"]))
print("| w | risk | eval seed | mean | CVaR_0.1 | violations / episode | goal reached |")
print("|---|---|---|---|---|---|---|")
for w, risk, seed, a in sorted(rows, key=lambda r: (r[0], r[1])):
    f = lambda k, p=2: f"{a[k]['mean']:.{p}f} ± {a[k]['std']:.{p}f}"
    goal = f"{100 * a['goal_reached']['mean']:.0f} %"
    print(f"| {w:g} | `{risk}` | {seed} | {f('mean')} | {f('cvar_0.1')} | {f('violations')} | {goal} |")
