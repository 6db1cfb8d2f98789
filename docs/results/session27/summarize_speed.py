#!/usr/bin/env python3
"""Markdown table of measure_speed.sh's JSON lines: per workload and thread count, each side's time
per round, and rsd's speed-up over the faster peer of the same round (peer time ÷ rsd time)."""
import json, sys
from collections import defaultdict

rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
ms = defaultdict(dict)  # (workload, threads) -> {(who, round): ms}
floor = {}
for r in rows:
    who, rnd, th = r["who"], r["round"], r.get("threads")
    if r.get("what") == "sgemm":
        print(f"1024³ sgemm, 1 thread: {r['gflops']:.1f} GFLOP/s ({r['cpu']}, {', '.join(r['cpu_features'])}, "
              f"OpenBLAS {r['blas_kernel']})\n")
        continue
    if r.get("what") == "pointmass_preset_200_steps":
        ms[("200 PointMass preset steps (s)", th)][(who, rnd)] = r["seconds"]
        continue
    if "train_step_ms" in r or r.get("what") == "train":
        key, value = "training step, batch 256 (ms)", r.get("train_step_ms", r.get("step_ms"))
    else:
        key, value = f"guided decision, {r['plans']} plan{'s' if r['plans'] > 1 else ''} (ms)", r["plan_ms"]
    ms[(key, th)][(who, rnd)] = value
    if who == "rsd" and "flop_floor_ms" in r:
        floor[(key, th, rnd)] = value / r["flop_floor_ms"]

print("| workload | threads | peer 1.13 (r1 / r2) | peer 2.5.1 (r1 / r2) | rsd (r1 / r2) | rsd ÷ its FLOP floor | "
      "faster peer ÷ rsd (r1 / r2) |")
print("|---|---|---|---|---|---|---|")
fmt = lambda v: "—" if v is None else (f"{v:,.0f}" if v >= 100 else f"{v:.1f}")
for (key, th), d in ms.items():
    cells, ratios, floors = [], [], []
    for who in ("peer-1.13", "peer-2.5", "rsd"):
        cells.append(" / ".join(fmt(d.get((who, r))) for r in (1, 2)))
    for r in (1, 2):
        peers = [d[(w, r)] for w in ("peer-1.13", "peer-2.5") if (w, r) in d]
        if peers and ("rsd", r) in d:
            ratios.append(f"{min(peers) / d[('rsd', r)]:.2f}×")
        if (key, th, r) in floor:
            floors.append(f"{floor[(key, th, r)]:.2f}")
    print(f"| {key} | {th} | {cells[0]} | {cells[1]} | {cells[2]} | {' / '.join(floors) or '—'} | "
          f"{' / '.join(ratios) or '—'} |")
