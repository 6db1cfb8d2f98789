"""Session 36, issue #20: tabulate eval_guide.sh folders. For each OUT (one guidance step and
scale over a row's five seeds) and the row's own evaluation (CELLS/s*/eval, the suite's, at the
preset's step) on the same seeds: per risk, mean ± sd over seeds of the mean return, CVaR_0.1,
violations per episode and goal rate; whether the dial is ordered seed by seed (CVaR_0.1
`cvar:0.1` ≥ `mean` ≥ `upper:0.1`; violations the other way round), and the paired difference in
`cvar:0.1`'s CVaR_0.1 against the preset's. Writes OUT/eval_guide.json (the per-seed figures).
Usage: eval_guide.py CELLS OUT [OUT ...]   (CELLS = the row's folder, or - to skip the preset)"""
import glob
import json
import os
import statistics
import sys

RISKS = ["cvar_0.1", "mean", "upper_0.1"]


def seeds_of(folder):
    out = {}
    for d in sorted(glob.glob(f"{folder}/s*")):
        if all(os.path.exists(f"{d}/{r}.json") for r in RISKS):
            out[os.path.basename(d)] = {r: json.load(open(f"{d}/{r}.json"))["aggregate"] for r in RISKS}
    return out


def value(agg, key):
    v = agg[key]
    return v["mean"] if isinstance(v, dict) else v


def row(name, per_seed):
    cells = []
    for r in RISKS:
        figs = []
        for key in ("mean", "cvar_0.1", "violations", "goal_reached"):
            xs = [value(per_seed[s][r], key) for s in per_seed]
            figs.append((statistics.mean(xs), statistics.stdev(xs) if len(xs) > 1 else 0.0))
        cells.append(f"{figs[0][0]:.2f} / {figs[1][0]:.2f} ± {figs[1][1]:.2f} / {figs[2][0]:.2f} / {figs[3][0]:.0%}")
    cv = sum(value(v["cvar_0.1"], "cvar_0.1") >= value(v["mean"], "cvar_0.1") >= value(v["upper_0.1"], "cvar_0.1")
             for v in per_seed.values())
    vi = sum(value(v["cvar_0.1"], "violations") <= value(v["mean"], "violations")
             <= value(v["upper_0.1"], "violations") for v in per_seed.values())
    print(f"| {name} | {len(per_seed)} | " + " | ".join(cells) + f" | {cv} of {len(per_seed)} | {vi} of {len(per_seed)} |")


def main():
    cells, outs = sys.argv[1], sys.argv[2:]
    print("| evaluation | seeds | `cvar:0.1` mean / CVaR_0.1 / violations / goal | `mean` | `upper:0.1` | CVaR_0.1 ordered | violations ordered |")
    print("|---|---|---|---|---|---|---|")
    preset = {}
    if cells != "-":
        preset = {os.path.basename(d): {r: json.load(open(f"{d}/eval/{r}.json"))["aggregate"] for r in RISKS}
                  for d in sorted(glob.glob(f"{cells}/s*")) if os.path.exists(f"{d}/eval/upper_0.1.json")}
    for out in outs:
        per_seed = seeds_of(out)
        if preset:
            row(f"{cells} (preset step, eval seed 1000)", {s: preset[s] for s in per_seed if s in preset})
        row(out, per_seed)
        if preset:
            diff = [value(per_seed[s]["cvar_0.1"], "cvar_0.1") - value(preset[s]["cvar_0.1"], "cvar_0.1")
                    for s in per_seed if s in preset]
            print(f"\npaired `cvar:0.1` CVaR_0.1, {out} − preset: " + ", ".join(f"{d:+.1f}" for d in diff) +
                  (f" (mean {statistics.mean(diff):+.1f} ± {statistics.stdev(diff):.1f} sd)\n" if len(diff) > 1 else "\n"))
        json.dump(per_seed, open(f"{out}/eval_guide.json", "w"), indent=1)


main()
