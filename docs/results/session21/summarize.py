#!/usr/bin/env python3
"""Prints speed.jsonl (session21/ or session23/measure_speed.sh) as one row per workload: each side's two rounds, 1 and 2 threads."""
import collections, json, sys

rows = collections.defaultdict(list)
for line in open(sys.argv[1] if len(sys.argv) > 1 else "speed.jsonl"):
    d = json.loads(line)
    if d.get("what") == "sgemm":  # session 23's measure_speed.sh records the machine's sgemm rate first
        print(f"sgemm 1024^3, {d['threads']} thread(s): {d['gflops']:.1f} GFLOP/s ({d['cpu']}, {d['blas_kernel']})")
        continue
    if "plan_ms" in d:
        name = f"plan {d['plans']}" + (f" {d['products']}" if d.get("products", "fp32") != "fp32" else "")
        ms = d["plan_ms"]
    elif "train_step_ms" in d:
        name = "train" + (f" {d['products']}" if d.get("products", "fp32") != "fp32" else "")
        ms = d["train_step_ms"]
    else:
        name, ms = d["what"], 1000 * d["seconds"]
    rows[(name, d["who"], d["threads"])].append(ms)
for key in sorted(rows):
    print(f"{key[0]:24s} {key[1]:12s} th{key[2]}  " + " / ".join(f"{v:,.0f}" for v in rows[key]))
