#!/usr/bin/env python3
"""Drive Gymnasium's rsd/RiskyPointMass-v0 with a run trained by `rsd train` (any algorithm).

    PYTHONPATH=build/python python3 examples/drive_gymnasium.py runs/pm --episodes 10 --risk cvar:0.1

Episode i starts from rsd.episode_seed(eval_seed, i), the seed `rsd eval --eval-seed` gives it, so
the returns printed here are the ones `rsd eval` writes to eval/<risk>_episodes.csv for that seed.
"""
import argparse
import json

import gymnasium
import numpy as np

import rsd


def run_episodes(run: str, episodes: int, eval_seed: int = 1000, risk: str | None = None, seed: int = -1):
    agent = rsd.load_agent(run, seed=seed)
    env = gymnasium.make("rsd/RiskyPointMass-v0")
    returns, violations = [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=rsd.episode_seed(eval_seed, i))
        total, risky, done = 0.0, 0, False
        while not done:
            action = agent.act(obs.astype(np.float32), risk=risk)
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            risky += int(info["risky"])
            done = terminated or truncated
        returns.append(total)
        violations.append(risky)
    return returns, violations


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--eval-seed", type=int, default=1000)
    parser.add_argument("--risk", default=None)
    parser.add_argument("--seed", type=int, default=-1, help="which trained seed (default: the first)")
    args = parser.parse_args()
    returns, violations = run_episodes(args.run, args.episodes, args.eval_seed, args.risk, args.seed)
    print(json.dumps({"returns": returns, "violations": violations, "mean": float(np.mean(returns))}))
