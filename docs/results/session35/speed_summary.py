"""Session 35: the speed table of measure_speed_bf16.sh's JSON lines (WHAT=plan and WHAT=train): ms per
guided decision (plan_ms) or training step (train_step_ms) for each side, and the faster peer's
time over rsd's within each round (side by side), as ranges over the rounds, per OpenBLAS kernel
set, workload and thread count.
Usage: speed_summary.py speed_bf16.jsonl train_bf16.jsonl"""
import collections
import json
import sys

rows = collections.defaultdict(dict)  # (coretype, workload, threads, round) -> who -> ms
for path in sys.argv[1:]:
    for line in open(path):
        d = json.loads(line)
        if "plan_ms" in d:
            workload, ms = f"guided decision, {d['plans']} plan{'s' if d['plans'] > 1 else ''}", d["plan_ms"]
        elif "train_step_ms" in d:
            workload, ms = f"training step, batch {d['batch']}", d["train_step_ms"]
        else:
            continue  # sgemm lines
        rows[(d["coretype"], workload, d["threads"], d["round"])][d["who"]] = ms

WHO = ("peer-1.13", "peer-2.5", "rsd-fp32", "rsd-bf16")


def span(values, fmt="{:,.0f}", unit=""):
    lo, hi = min(values), max(values)
    return fmt.format(lo) + unit if lo == hi or len(values) == 1 else f"{fmt.format(lo)}–{fmt.format(hi)}{unit}"


print("| OpenBLAS | workload | threads | peer 1.13 | peer 2.5.1 | rsd FP32 | rsd BF16 | faster peer ÷ rsd FP32 | faster peer ÷ rsd BF16 |")
print("|---|---|---|---|---|---|---|---|---|")
for core, workload, threads in sorted({k[:3] for k in rows}):
    rounds = [rows[k] for k in sorted(rows) if k[:3] == (core, workload, threads)]
    ms = {w: [r[w] for r in rounds] for w in WHO}
    ratio = {w: [min(r["peer-1.13"], r["peer-2.5"]) / r[w] for r in rounds] for w in ("rsd-fp32", "rsd-bf16")}
    print(f"| {core} | {workload} | {threads} | " + " | ".join(span(ms[w]) for w in WHO) + " | "
          + " | ".join(span(ratio[w], "{:.2f}", "×") for w in ("rsd-fp32", "rsd-bf16")) + " |")
