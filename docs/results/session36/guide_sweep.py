"""Session 36, issue #20: summarise guide_sweep.sh folders (one per trained seed). Per guidance
step, scale and risk: the guiding critic's CVaR_0.1 and mean of the 256 final plans (its 32
quantiles at t_min), the share of plans entering the disk, and the raw gradient's RMS where it
guided. Writes OUT/guide_sweep.json (the plan CSVs stay out of the repository).
Usage: guide_sweep.py OUT [OUT ...]"""
import glob
import json
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "session35"))
from dial_plans import enters_disk, read  # noqa: E402

print("| seed folder | step | w | risk | critic CVaR_0.1 | critic mean | plans entering the disk | raw gradient RMS |")
print("|---|---|---|---|---|---|---|---|")
for out in sys.argv[1:]:
    rows = []
    for path in glob.glob(f"{out}/*_w*_*.json"):
        if path.endswith("guide_sweep.json"):
            continue
        m = re.match(r"(\w+)_w([0-9.]+)_(.+)\.json", os.path.basename(path))
        norm, w, risk = m.group(1), float(m.group(2)), m.group(3)
        s = json.load(open(path))
        plans = read(path[:-5] + ".csv")
        rows.append({"norm": norm, "w": w, "risk": risk, "critic_cvar_0.1": s["predicted_cvar_0.1"],
                     "critic_mean": s["predicted_mean"],
                     "enter_disk": sum(enters_disk(p["xy"]) for p in plans) / len(plans),
                     "guide_rms_mean": s.get("guide_rms_mean")})
    order = {"mean": 0, "cvar_0.1": 1, "upper_0.1": 2}
    rows.sort(key=lambda r: (r["norm"], r["w"], order.get(r["risk"], 9)))
    for r in rows:
        print(f"| {out} | {r['norm']} | {r['w']:g} | `{r['risk']}` | {r['critic_cvar_0.1']:.1f} | "
              f"{r['critic_mean']:.1f} | {r['enter_disk']:.0%} | {r['guide_rms_mean']:.4f} |")
    json.dump(rows, open(f"{out}/guide_sweep.json", "w"), indent=1)
