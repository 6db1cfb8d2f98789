#!/usr/bin/env python3
"""How much of a PointMass dataset's lower tail the critic can learn from (issue #20's "data coverage
of the risky region"). Reads a D4RL-layout file written by `rsd collect`, prints and writes JSON:
risky steps, penalties fired, episodes entering the disk, and where the lowest 10 % of the critic's
training targets (discounted returns-to-go, gamma 0.99 to the episode's end, paper eq. 6) come from.
Usage: data_coverage.py FILE.h5 OUT.json   (needs h5py and numpy: the project's .venv has them)."""
import json, sys
import h5py
import numpy as np

path, out = sys.argv[1], sys.argv[2]
gamma = 0.99
with h5py.File(path, "r") as f:
    rewards = f["rewards"][:].astype(np.float64)
    ends = np.where(f["terminals"][:] | f["timeouts"][:])[0]
    risky = f["infos/risky"][:] > 0.5
    penalized = f["infos/penalized"][:] > 0.5
starts = np.r_[0, ends[:-1] + 1]
return_to_go = np.zeros_like(rewards)
penalty_ahead = np.zeros(len(rewards), bool)  # a penalty fires at this step or later in its episode
episode_of = np.zeros(len(rewards), int)
entering, penalised = 0, 0
for i, (s, e) in enumerate(zip(starts, ends)):
    acc = 0.0
    for t in range(e, s - 1, -1):
        acc = rewards[t] + gamma * acc
        return_to_go[t] = acc
    fired = np.where(penalized[s:e + 1])[0]
    if len(fired):
        penalty_ahead[s:s + fired.max() + 1] = True
        penalised += 1
    entering += int(risky[s:e + 1].any())
    episode_of[s:e + 1] = i
tail = return_to_go <= np.quantile(return_to_go, 0.1)
summary = {
    "file": path, "steps": int(len(rewards)), "episodes": int(len(ends)),
    "risky_steps": int(risky.sum()), "penalties": int(penalized.sum()),
    "penalties_per_risky_step": float(penalized.sum() / max(1, risky.sum())),
    "episodes_entering_risky_region": entering, "episodes_with_a_penalty": penalised,
    "steps_whose_return_to_go_holds_a_penalty": int(penalty_ahead.sum()),
    "return_to_go_quantiles": {q: float(np.quantile(return_to_go, float(q))) for q in ["0.05", "0.1", "0.5"]},
    "lowest_10pct_steps": int(tail.sum()),
    "lowest_10pct_holding_a_penalty": float(penalty_ahead[tail].mean()),
    "lowest_10pct_distinct_episodes": int(len(set(episode_of[tail]))),
}
print(json.dumps(summary, indent=2))
with open(out, "w") as f:
    json.dump(summary, f, indent=2)
    f.write("\n")
