"""Held-out episodes (rsd eval --eval-seed 2000, not the protocol's 1000): each RS-Diffuser cell of
the PointMass suite at cvar:0.1 and w = 3, 10, 30. Files: <row>_s<seed>_w<w>.json, copied from
  rsd eval --run results/pm_portable/cells/pointmass-buffer/<row>/s<seed> --env risky-pointmass \
    --episodes 100 --eval-seed 2000 --jobs 1 --threads 1 --risk cvar:0.1 --scale <w> \
    --candidates <1 | 4 for the ranked extra> --out DIR      (DIR/cvar_0.1.json)
Usage: python3 summary.py"""
import collections, glob, json, os, statistics
here = os.path.dirname(os.path.abspath(__file__))
rows = collections.defaultdict(list)
for path in sorted(glob.glob(os.path.join(here, "*_w*.json"))):
    name = os.path.basename(path)[:-5]
    row_seed, w = name.rsplit("_w", 1)
    row, seed = row_seed.rsplit("_", 1)
    rows[(row, int(w))].append(json.load(open(path))["per_seed"][0])
print("| row | w | seeds | mean | CVaR_0.1 | violations / episode | goal reached |")
print("|---|---|---|---|---|---|---|")
for (row, w), seeds in sorted(rows.items()):
    def cell(metric):
        v = [s[metric] for s in seeds]
        return f"{statistics.mean(v):.2f} ± {statistics.stdev(v):.2f}".replace("-", "−")
    goal = 100 * statistics.mean(s["goal_reached"] for s in seeds)
    print(f"| {row} | {w} | {len(seeds)} | {cell('mean')} | {cell('cvar_0.1')} | {cell('violations')} | {goal:.0f} % |")
