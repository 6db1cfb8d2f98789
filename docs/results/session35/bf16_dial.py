"""Session 35: the risk dial under BF16 planning products (AVX512-BF16) against FP32, on the same
models, episodes and penalty streams. Usage: bf16_dial.py FP32_EVAL_DIR BF16_EVAL_DIR [...pairs]"""
import json
import sys

args = sys.argv[1:]
for fp32_dir, bf16_dir in zip(args[::2], args[1::2]):
    print(fp32_dir, "vs", bf16_dir)
    print("| risk | mean FP32 / BF16 | CVaR_0.1 FP32 / BF16 | violations per episode FP32 / BF16 | goal FP32 / BF16 |")
    print("|---|---|---|---|---|")
    for risk in ("cvar_0.1", "mean", "upper_0.1"):
        a = json.load(open(f"{fp32_dir}/{risk}.json"))
        b = json.load(open(f"{bf16_dir}/{risk}.json"))
        assert b.get("inference_products") == "bf16" and a.get("inference_products") == "fp32"
        fa, fb = a["aggregate"], b["aggregate"]
        cells = [f"{fa[k]['mean']:.2f} / {fb[k]['mean']:.2f}" for k in ("mean", "cvar_0.1", "violations", "goal_reached")]
        print(f"| {risk} | " + " | ".join(cells) + " |")
