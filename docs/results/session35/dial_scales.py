"""Session 35, issue #20: `mean` against `cvar:0.1` guidance at several guidance scales w, on the
plans alone (no evaluation episode). Each folder OUT_w<W> holds `rsd plan --run RUN --state
0.9,0.9,0.1,0.1 --risk mean|cvar:0.1 --scale W -n 256 --sample-seed 0 --out …` CSVs (the preset's
w = 10 folder is dial_plans.sh's OUT). Prints, per seed and w, the guiding critic's CVaR_0.1 of
the plans under each risk and their share entering the disk, and writes OUT/dial_scales.json.
Usage: dial_scales.py OUT [OUT ...]   (reads OUT_w1, OUT_w3, OUT, OUT_w30)"""
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(__file__))
from dial_plans import cvar, enters_disk, read  # noqa: E402

print("| seed folder | w | critic CVaR_0.1: `cvar:0.1` / `mean` plans | plans entering the disk: `cvar:0.1` / `mean` |")
print("|---|---|---|---|")
for out in sys.argv[1:]:
    summary = {}
    for w, folder in ((1, f"{out}_w1"), (3, f"{out}_w3"), (10, out), (30, f"{out}_w30")):
        figures = {}
        for risk in ("cvar_0.1", "mean"):
            plans = read(f"{folder}/{risk}.csv")
            figures[risk] = {"critic_cvar_0.1": statistics.mean(cvar(p["q"]) for p in plans),
                             "enter_disk": sum(enters_disk(p["xy"]) for p in plans) / len(plans)}
        summary[str(w)] = figures
        c, m = figures["cvar_0.1"], figures["mean"]
        print(f"| {out} | {w} | {c['critic_cvar_0.1']:.1f} / {m['critic_cvar_0.1']:.1f} | "
              f"{c['enter_disk']:.0%} / {m['enter_disk']:.0%} |")
    json.dump(summary, open(f"{out}/dial_scales.json", "w"), indent=1)
