"""Session 35, issue #20: summarise dial_plans.sh folders (one per trained seed). Per risk: the
share of the 256 plans that enter the disk (centre (0.5, 0.5), radius 0.3: the risky region),
the critic's CVaR_0.1 and mean of those plans from their 32 predicted quantiles (each of mass
1/32: CVaR_0.1 = (q0 + q1 + q2 + 0.2·q3) / 3.2), and the mean distance (over frames, in state
units) between plan i under this risk and plan i under `mean` — the same sampling noise, so only
guidance differs. Writes each folder's figures to OUT/dial_summary.json as well (the plan CSVs are
2.8 MB each; the JSONs are what docs/results/session35/dial_plans/ keeps).
Usage: dial_plans.py [--extra RISK,...] OUT [OUT ...] (extra risks as dial_plans.sh names its
files: wang_-0.75, cvar_0.25)"""
import csv
import json
import math
import statistics
import sys

RISKS = ["none", "mean", "cvar_0.1", "upper_0.1"]


def read(path):
    plans = {}
    for row in csv.DictReader(open(path)):
        p = plans.setdefault(int(row["plan"]), {"xy": [], "q": None})
        p["xy"].append((float(row["s0"]), float(row["s1"])))
        if p["q"] is None:
            p["q"] = [float(row[f"q{i}"]) for i in range(32)]
    return [plans[i] for i in sorted(plans)]


def enters_disk(xy):
    return any(math.hypot(x - 0.5, y - 0.5) <= 0.3 for x, y in xy)


def cvar(q):
    return (q[0] + q[1] + q[2] + 0.2 * q[3]) / 3.2


def distance(a, b):
    return statistics.mean(math.hypot(x1 - x2, y1 - y2) for (x1, y1), (x2, y2) in zip(a, b))


def main():
    global RISKS
    print("| seed folder | risk | plans entering the disk | critic CVaR_0.1 of the plans | critic mean | distance to the `mean` plans |")
    print("|---|---|---|---|---|---|")
    args = sys.argv[1:]
    if args[:1] == ["--extra"]:
        RISKS += args[1].split(",")
        args = args[2:]
    for out in args:
        plans = {r: read(f"{out}/{r}.csv") for r in RISKS}
        summary = {}
        for r in RISKS:
            ps = plans[r]
            share = sum(enters_disk(p["xy"]) for p in ps) / len(ps)
            c = statistics.mean(cvar(p["q"]) for p in ps)
            m = statistics.mean(statistics.mean(p["q"]) for p in ps)
            d = statistics.mean(distance(p["xy"], q["xy"]) for p, q in zip(ps, plans["mean"]))
            print(f"| {out} | `{r}` | {share:.0%} | {c:.1f} | {m:.1f} | {d:.3f} |")
            summary[r] = {"plans": len(ps), "enter_disk": share, "critic_cvar_0.1": c, "critic_mean": m,
                          "distance_to_mean_plans": d}
        json.dump(summary, open(f"{out}/dial_summary.json", "w"), indent=1)


if __name__ == "__main__":
    main()
