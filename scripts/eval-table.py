#!/usr/bin/env python3
"""Prints a Markdown table row per rsd eval JSON: mean ± std over seeds of each metric, violations
per episode and summed over the evaluation's episodes (the paper's tables use the sum).

  scripts/eval-table.py runs/cql/eval/mean.json runs/codac/eval/cvar_0.1.json
"""
import json
import sys


def steps(e):
    """The training step the evaluated checkpoints hold (an earlier one with `rsd eval --checkpoint`)."""
    done = set(e.get("checkpoint_steps", []))
    return str(done.pop()) if len(done) == 1 else str(e.get("train_steps", ""))


def cell(a, key, scale=1.0):
    return f"{a[key]['mean'] * scale:.2f} ± {a[key]['std'] * scale:.2f}"


print("| algorithm | risk | steps | seeds | mean | median | CVaR_0.1 | violations / episode | violations / 100 episodes | goal reached |")
print("|---|---|---|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    e = json.load(open(path))
    a = e["aggregate"]
    print(f"| {e.get('algo', 'rs-diffuser')} | `{e['risk']}` | {steps(e)} | {a['seeds']} | "
          f"{cell(a, 'mean')} | {cell(a, 'median')} | {cell(a, 'cvar_0.1')} | {cell(a, 'violations')} | "
          f"{cell(a, 'violations', 100.0)} | {cell(a, 'goal_reached')} |")
