"""Benchmark of KTD-SARSA: the update per transition and Bonus-Greedy action selection.

Prints one JSON line per case::

    {"name": "ktd_update", "median_s": ..., "p90_s": ..., "runs": ..., "parameters": {...}}

then one final line with the speed-ups over the baselines and a check that the fast and the
naive KTD give the same θ̄ and P.

The value function is the real one: the default summary space (`his.summary`), the default
features (`his.features`, 11 actions × 52 = 572 weights), a covariance that has already
absorbed 2,000 transitions (so P is dense), and random summary states.

Cases:
- ``ktd_update``: `KTDSarsa.update` on a SARSA transition (h non-zero on two action blocks);
- ``ktd_update_naive``: the same Kalman update written plainly with dense matrices (P·h over
  all of P, K = Ph/P_r, P − P_r·KKᵀ, an explicit (P + Pᵀ)/2 and P + ηI with a full identity),
  the in-run baseline of the structure-exploiting one;
- ``td0_update``: a plain SARSA-TD(0) update θ ← θ + α(r + γθᵀφ′ − θᵀφ)φ, the cost floor of
  any learner that keeps no covariance;
- ``select_bonus_greedy``: `LearntPolicy.scores` + argmax over all 11 actions, features
  included (block-wise Q̄ and σ_Q);
- ``select_bonus_greedy_naive``: the same with dense φ(s,b) per action and σ²_Q = φᵀPφ over
  all of P;
- ``select_greedy_td0``: dense Q = θᵀφ(s,b) per action, no uncertainty;
- ``policy_act``: `LearntPolicy.act` while training (selection + the KTD update of the
  previous transition), what one dialogue turn costs the policy.

Usage: ``python benchmarks/bench_ktd.py [--quick]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np

from his.learning_config import KTDConfig
from his.learnt import LearntPolicy
from his.summary import SUMMARY_ACTIONS, SummaryState

USER_ACTS = ("none", "inform", "affirm", "negate", "request", "null")


def random_state(rng: np.random.Generator) -> SummaryState:
    b_top = float(rng.random())
    return SummaryState(
        b_top, float(rng.random() * (1.0 - b_top)), str(rng.choice(USER_ACTS)),
        str(rng.choice(["none", "unique", "non-unique"])),
        str(rng.choice(["none", "informed", "grounded", "requested"])),
        str(rng.choice(["none", "consistent", "divergent"])),
    )


def timed(function: Callable[[int], object], runs: int) -> list[float]:
    times = []
    for i in range(runs):
        start = time.perf_counter()
        function(i)
        times.append(time.perf_counter() - start)
    return times


def report(name: str, times: list[float], parameters: dict[str, object]) -> float:
    ordered = sorted(times)
    median = statistics.median(ordered)
    p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
    print(json.dumps({"name": name, "median_s": median, "p90_s": p90, "runs": len(times),
                      "parameters": parameters}))
    return median


class NaiveKTD:
    """The KTD update written plainly on dense matrices (the baseline)."""

    def __init__(self, mean: np.ndarray, covariance: np.ndarray, config: KTDConfig) -> None:
        self.theta = mean.copy()
        self.p = covariance.copy()
        self.config = config
        self.identity = np.eye(len(mean))

    def update(self, phi: np.ndarray, reward: float, next_phi: np.ndarray | None) -> None:
        c = self.config
        h = phi if next_phi is None else phi - c.gamma * next_phi
        self.p = self.p + c.process_noise * self.identity
        ph = self.p @ h
        p_r = float(h @ ph) + c.observation_noise
        k = ph / p_r
        self.theta = self.theta + k * (reward - float(self.theta @ h))
        self.p = self.p - p_r * np.outer(k, k)
        self.p = (self.p + self.p.T) / 2.0

    def select(self, phis: np.ndarray) -> int:
        q = phis @ self.theta
        sigma = np.sqrt(np.maximum(np.einsum("ki,ij,kj->k", phis, self.p, phis), 0.0))
        c = self.config
        return int(np.argmax(q + c.bonus_beta * sigma / (c.bonus_beta0 + sigma)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs (a smoke test)")
    args = parser.parse_args()
    runs = 200 if args.quick else 2000
    rng = np.random.default_rng(0)

    policy = LearntPolicy(rng=np.random.default_rng(1))
    features = policy.features
    for _ in range(2000):  # a dense, realistic P
        policy.act(random_state(rng), SUMMARY_ACTIONS)
        policy.observe(-1.0, done=bool(rng.random() < 0.2))
    policy.end_dialogue()
    params = {"dimension": features.dimension, "actions": len(features.actions),
              "block_size": features.block_size}

    transitions = []
    for _ in range(runs):
        s, s2 = random_state(rng), random_state(rng)
        a, a2 = rng.choice(SUMMARY_ACTIONS, size=2)
        done = bool(rng.random() < 0.2)
        transitions.append((features.features(s, str(a)), float(rng.normal(-1, 3)),
                            None if done else features.features(s2, str(a2))))

    ktd = policy.ktd
    naive = NaiveKTD(np.array(ktd.mean), np.array(ktd.covariance), policy.config)
    fast = report("ktd_update", timed(lambda i: ktd.update(*transitions[i]), runs), params)
    slow = report("ktd_update_naive", timed(lambda i: naive.update(*transitions[i]), runs), params)
    same = bool(np.allclose(naive.theta, ktd.mean, atol=1e-8)
                and np.allclose(naive.p, ktd.covariance, atol=1e-8))

    theta, alpha, gamma = np.zeros(features.dimension), 0.05, policy.config.gamma

    def td0(i: int) -> None:
        phi, reward, next_phi = transitions[i]
        target = reward if next_phi is None else reward + gamma * float(theta @ next_phi)
        theta[:] += alpha * (target - float(theta @ phi)) * phi

    td = report("td0_update", timed(td0, runs), params)

    states = [random_state(rng) for _ in range(runs)]
    policy.training = True

    def select(i: int) -> None:
        _, _, score = policy.scores(states[i], SUMMARY_ACTIONS)
        int(np.argmax(score))

    def select_naive(i: int) -> None:
        naive.select(np.stack([features.features(states[i], a) for a in SUMMARY_ACTIONS]))

    def select_td0(i: int) -> None:
        phis = np.stack([features.features(states[i], a) for a in SUMMARY_ACTIONS])
        int(np.argmax(phis @ theta))

    select_fast = report("select_bonus_greedy", timed(select, runs), params)
    select_slow = report("select_bonus_greedy_naive", timed(select_naive, runs), params)
    report("select_greedy_td0", timed(select_td0, runs), params)

    def act(i: int) -> None:
        policy.act(states[i], SUMMARY_ACTIONS)
        policy.observe(-1.0, done=i % 5 == 4)

    report("policy_act", timed(act, runs), params)
    print(json.dumps({
        "name": "summary",
        "update_speedup_vs_naive": round(slow / fast, 2),
        "update_cost_vs_td0": round(fast / td, 1),
        "select_speedup_vs_naive": round(select_slow / select_fast, 2),
        "fast_equals_naive": same,
    }))


if __name__ == "__main__":
    main()
