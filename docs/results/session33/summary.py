"""Summarises noise_time_scores.sh's JSON files: per diffusion time, each path's predicted
CVaR_0.1 and mean (average ± spread over the 4 noise draws). Usage: summary.py DIR"""
import glob
import json
import os
import re
import statistics
import sys

PATHS = ["cross", "detour_down_left", "detour_left_down"]


def read_scores(folder):
    """(t, path) -> [(predicted CVaR_0.1, predicted mean)] over the noise draws in folder."""
    scores = {}
    for name in glob.glob(os.path.join(folder, "*_t*_draw*.json")):
        m = re.match(r"(.+)_t([0-9.]+)_draw\d+\.json", os.path.basename(name))
        s = json.load(open(name))
        scores.setdefault((float(m.group(2)), m.group(1)), []).append((s["predicted_cvar_0.1"], s["predicted_mean"]))
    return scores


if __name__ == "__main__":
    scores = read_scores(sys.argv[1])
    paths = PATHS
    print("| t | " + " | ".join(f"{p} CVaR_0.1 / mean" for p in paths) + " |")
    print("|---" * (len(paths) + 1) + "|")
    for t in sorted({t for t, _ in scores}):
        cells = []
        for p in paths:
            v = scores.get((t, p), [])
            if not v:
                cells.append("")
                continue
            c = [x[0] for x in v]
            mu = [x[1] for x in v]
            cells.append(f"{statistics.mean(c):.1f} ± {statistics.pstdev(c):.1f} / {statistics.mean(mu):.1f}")
        print(f"| {t:g} | " + " | ".join(cells) + " |")
