"""Benchmark of the Gymnasium environment beside the simulation loop, in the same run.

Drives `scenarios.experiment.gym_env.DialogueEnv` on the flat with a random policy (each step a
uniform draw among the admissible actions, from a seeded generator: the run is reproducible)
and, in the same process, runs `bahis simulate`'s dialogue loop (`DialogueRunner`, one
worker) on the same seed, so the two rates are measured under the same load. Times are CPU
times of this process (`time.process_time`), not wall-clock ones, so that other processes on
the machine weigh less; each figure is the median of ``--repeats`` rounds, the two measurements
interleaved. Prints one JSON line per round and a summary line::

    {"name": "gym", "round": 0, "episodes": 200, "steps": ..., "cpu_s": ...,
     "steps_per_s": ..., "episodes_per_s": ...}
    {"name": "simulate", "round": 0, "policy": "ba-hdc", "dialogues": 200, "cpu_s": ...,
     "dialogues_per_s": ...}
    {"name": "summary", "steps_per_s": ..., "episodes_per_s": ..., "dialogues_per_s": ...,
     "steps_per_episode": ...}

Neither loop carries the command out in the world (an episode's or an unlogged dialogue's
outcome is decided when the command is issued), and both restart one dialogue manager per user,
so an episode costs about what a simulated dialogue does.

Usage: ``python benchmarks/bench_gym.py [--episodes N] [--repeats R] [--policy P] [--quick]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from scenarios.experiment.gym_env import DialogueEnv, DialogueEnvConfig
from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig

SEED = 1
WARM_UP = 10
"""Episodes and dialogues run before timing (lazy imports, the matcher's first reads)."""


def random_episodes(env: DialogueEnv, first: int, episodes: int,
                    rng: np.random.Generator) -> int:
    """Plays ``episodes`` episodes from index ``first`` with a random masked policy; returns
    the number of steps."""
    steps = 0
    for index in range(first, first + episodes):
        _, info = env.reset(seed=SEED, options={"index": index})
        done = False
        while not done:
            mask = info["action_mask"]
            action = int(rng.choice(np.flatnonzero(mask)))
            _, _, terminated, truncated, info = env.step(action)
            steps += 1
            done = terminated or truncated
    return steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300,
                        help="episodes (and simulated dialogues) per round")
    parser.add_argument("--repeats", type=int, default=3, help="rounds (medians are reported)")
    parser.add_argument("--policy", default="ba-hdc", help="the simulated dialogues' policy")
    parser.add_argument("--quick", action="store_true", help="100 episodes, 1 round")
    args = parser.parse_args()
    episodes, repeats = (100, 1) if args.quick else (args.episodes, args.repeats)

    env = DialogueEnv("flat", DialogueEnvConfig(belief_aware=args.policy.startswith("ba-")))
    runner = DialogueRunner(RunnerSpec("flat", args.policy, SimulationConfig(), SEED))
    rng = np.random.default_rng(SEED)
    random_episodes(env, 0, WARM_UP, rng)
    for i in range(WARM_UP):
        runner.run(i)

    gym_rates, episode_rates, sim_rates, lengths = [], [], [], []
    first = WARM_UP
    for r in range(repeats):
        begin = time.process_time()
        steps = random_episodes(env, first, episodes, rng)
        spent = time.process_time() - begin
        gym_rates.append(steps / spent)
        episode_rates.append(episodes / spent)
        lengths.append(steps / episodes)
        print(json.dumps({"name": "gym", "round": r, "episodes": episodes, "steps": steps,
                          "cpu_s": round(spent, 3), "steps_per_s": round(steps / spent, 1),
                          "episodes_per_s": round(episodes / spent, 1)}), flush=True)
        begin = time.process_time()
        for i in range(first, first + episodes):
            runner.run(i)
        spent = time.process_time() - begin
        sim_rates.append(episodes / spent)
        print(json.dumps({"name": "simulate", "round": r, "policy": args.policy,
                          "dialogues": episodes, "cpu_s": round(spent, 3),
                          "dialogues_per_s": round(episodes / spent, 1)}), flush=True)
        first += episodes
    print(json.dumps({
        "name": "summary", "episodes": episodes, "repeats": repeats,
        "steps_per_s": round(statistics.median(gym_rates), 1),
        "episodes_per_s": round(statistics.median(episode_rates), 1),
        "dialogues_per_s": round(statistics.median(sim_rates), 1),
        "steps_per_episode": round(statistics.median(lengths), 2),
    }), flush=True)


if __name__ == "__main__":
    main()
