"""What each method's CVaR_0.1 tail is made of on Risky PointMass: per seed, the worst 10 of the
100 protocol episodes (rsd eval's <risk>_episodes.csv, copied into episodes/), how many of them
reached the goal and how many drew a penalty. Usage: python3 tail_composition.py"""
import csv, glob, os, collections
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "episodes")
groups = collections.defaultdict(list)
for path in sorted(glob.glob(os.path.join(here, "*_episodes.csv"))):
    name = os.path.basename(path)[: -len("_episodes.csv")]
    method, seed, setting = name.split("_", 2)
    rows = sorted(csv.DictReader(open(path)), key=lambda r: float(r["return"]))[:10]
    groups[(method, setting)].append((sum(int(r["reached_goal"]) for r in rows),
                                      sum(1 for r in rows if int(r["penalties"]) > 0),
                                      sum(int(r["penalties"]) for r in rows),
                                      sum(float(r["return"]) for r in rows) / 10))
print("| method | setting | seeds | of the worst 10: reached the goal | with a penalty | penalties | mean return |")
print("|---|---|---|---|---|---|---|")
for (method, setting), v in groups.items():
    n = len(v)
    mean = lambda i: sum(x[i] for x in v) / n
    row = f"| {method} | {setting} | {n} | {mean(0):.1f} | {mean(1):.1f} | {mean(2):.1f} | {mean(3):.1f} |"
    print(row.replace("| -", "| −"))
