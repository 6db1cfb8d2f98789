"""Per-seed, paired: two RS-Diffuser rows of a PointMass suite — by default the paper row (uniform
critic times) against the rs-diffuser-lowt extra (critic_time_power = 3) — on pointmass_detours_cpu
or pointmass_cpu, the same data, seeds and 100 protocol episodes for both rows. Prints mean /
CVaR_0.1 / violations per episode for each risk and guidance scale, then the CVaR_0.1 differences
(second row − first). Usage: paired.py [RESULTS] [FIRST_ROW SECOND_ROW]
(default results/pm_detours; or results/pm_portable, or an exported docs/results/suites/<suite>;
e.g. `paired.py results/pointmass_detours_cpu rs-diffuser-lowt rs-diffuser-lowt5`)."""
import json
import os
import statistics
import sys

results = sys.argv[1] if len(sys.argv) > 1 else "results/pm_detours"
first, second = sys.argv[2:4] if len(sys.argv) > 3 else ("rs-diffuser", "rs-diffuser-lowt")
base = os.path.join(results, "cells", "pointmass-buffer")
columns = [("cvar:0.1", "cvar_0.1.json"), ("mean", "mean.json"), ("upper:0.1", "upper_0.1.json"),
           ("w = 0", "scale_0/none.json"), ("cvar, w = 3", "scale_3/cvar_0.1.json"),
           ("cvar, w = 30", "scale_30/cvar_0.1.json")]


def figures(path):
    if not os.path.exists(path):
        return None
    j = json.load(open(path))
    a = j.get("aggregate", j)
    get = lambda k: a[k]["mean"] if isinstance(a.get(k), dict) else a.get(k)
    return get("mean"), get("cvar_0.1"), get("violations")


rows = {}
print("| seed | row | " + " | ".join(c for c, _ in columns) + " |")
print("|---" * (len(columns) + 2) + "|")
for seed in range(5):
    for method in [first, second]:
        cells = [figures(os.path.join(base, method, f"s{seed}", "eval", f)) for _, f in columns]
        if all(c is None for c in cells):
            continue
        rows[(seed, method)] = cells
        text = ["" if c is None else f"{c[0]:.2f} / {c[1]:.2f} / {c[2]:.2f}" for c in cells]
        print(f"| {seed} | {method} | " + " | ".join(text) + " |")
print()
for i, (name, _) in enumerate(columns):
    diffs = [rows[(s, second)][i][1] - rows[(s, first)][i][1]
             for s in range(5) if (s, second) in rows and (s, first) in rows
             and rows[(s, second)][i] and rows[(s, first)][i]]
    if diffs:
        sd = statistics.stdev(diffs) if len(diffs) > 1 else float("nan")
        print(f"{name}: CVaR_0.1 {second} − {first} per seed {[round(d, 2) for d in diffs]}, "
              f"mean {statistics.mean(diffs):.2f} ± {sd:.2f} (sd), {sum(d > 0 for d in diffs)} of {len(diffs)} better")
for method in [first, second]:
    ordered = [s for s in range(5) if (s, method) in rows and all(rows[(s, method)][i] for i in range(3))
               and rows[(s, method)][0][1] >= rows[(s, method)][1][1] >= rows[(s, method)][2][1]]
    seen = [s for s in range(5) if (s, method) in rows and all(rows[(s, method)][i] for i in range(3))]
    print(f"{method}: CVaR_0.1 ordered cvar ≥ mean ≥ upper in seeds {ordered} of {seen}")
