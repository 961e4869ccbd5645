"""KTD-SARSA: the Kalman update of spec/dialogue.md, its convergence, and P kept SPD."""

from __future__ import annotations

import numpy as np
import pytest

from his.errors import PolicyError
from his.ktd import KTDSarsa
from his.learning_config import KTDConfig


def one_hot(i: int, n: int) -> np.ndarray:
    out = np.zeros(n)
    out[i] = 1.0
    return out


def test_update_is_the_closed_form_of_the_spec() -> None:
    rng = np.random.default_rng(0)
    config = KTDConfig(prior_variance=3.0, process_noise=1e-3, observation_noise=0.5, gamma=0.9)
    ktd = KTDSarsa(6, config)
    for _ in range(5):  # a non-trivial P first
        ktd.update(rng.normal(size=6), rng.normal(), rng.normal(size=6))
    theta, p = ktd.mean.copy(), ktd.covariance.copy()
    phi, next_phi, reward = rng.normal(size=6), rng.normal(size=6), 2.5
    error = ktd.update(phi, reward, next_phi)

    p = p + 1e-3 * np.eye(6)  # random-walk prediction
    h = phi - 0.9 * next_phi
    r_hat = theta @ h
    p_r = h @ p @ h + 0.5
    k = p @ h / p_r
    assert error == pytest.approx(reward - r_hat)
    np.testing.assert_allclose(ktd.mean, theta + k * (reward - r_hat), rtol=1e-12)
    np.testing.assert_allclose(ktd.covariance, p - p_r * np.outer(k, k), rtol=1e-10, atol=1e-12)


def test_terminal_transition_has_no_gamma_term() -> None:
    # the last transition of a dialogue observes r = θᵀφ(s,a): recomputed independently
    rng = np.random.default_rng(2)
    config = KTDConfig(prior_variance=2.0, process_noise=1e-3, observation_noise=0.5, gamma=0.9)
    ktd = KTDSarsa(4, config)
    ktd.update(rng.normal(size=4), rng.normal(), rng.normal(size=4))  # a non-trivial P first
    theta, p = ktd.mean.copy(), ktd.covariance.copy() + 1e-3 * np.eye(4)
    phi, reward = rng.normal(size=4), 3.0
    error = ktd.update(phi, reward)  # no next action: h = φ(s,a), no −γφ(s′,a′)

    p_r = phi @ p @ phi + 0.5
    k = p @ phi / p_r
    assert error == pytest.approx(reward - theta @ phi)
    np.testing.assert_allclose(ktd.mean, theta + k * (reward - theta @ phi), rtol=1e-12)
    np.testing.assert_allclose(ktd.covariance, p - p_r * np.outer(k, k), rtol=1e-10, atol=1e-12)


def test_converges_on_a_noisy_bandit() -> None:
    rng = np.random.default_rng(1)
    means = np.array([1.0, 5.0, -2.0])
    ktd = KTDSarsa(3, KTDConfig())
    for step in range(1500):
        arm = step % 3
        ktd.update(one_hot(arm, 3), means[arm] + rng.normal())
    estimated = [ktd.value(one_hot(i, 3)) for i in range(3)]
    np.testing.assert_allclose(estimated, means, atol=0.2)
    _, sigma = ktd.values(np.eye(3))
    assert np.all(sigma < 0.1)  # 500 observations each: σ ≈ 1/√500


def test_converges_to_the_q_values_of_a_chain() -> None:
    # 0 → 1 → 2 → 3 → end, reward −1 per step and +10 on leaving state 3; tabular features.
    gamma, n = 0.9, 4
    ktd = KTDSarsa(n, KTDConfig(gamma=gamma))
    for _ in range(300):
        for state in range(n - 1):
            ktd.update(one_hot(state, n), -1.0, one_hot(state + 1, n))
        ktd.update(one_hot(n - 1, n), 10.0)
    expected = [10.0]
    for _ in range(n - 1):
        expected.insert(0, -1.0 + gamma * expected[0])
    np.testing.assert_allclose([ktd.value(one_hot(s, n)) for s in range(n)], expected, atol=0.05)


def test_sarsa_control_on_a_chain_prefers_the_shorter_path() -> None:
    # From state 0, "go" reaches the goal (+10) in one step; "wait" costs −1 and stays.
    ktd = KTDSarsa(4, KTDConfig(gamma=0.95))  # features: (state 0, go), (state 0, wait), ...
    go, wait = one_hot(0, 4), one_hot(1, 4)
    for _ in range(200):
        ktd.update(wait, -1.0, go)
        ktd.update(go, 10.0)
    assert ktd.value(go) == pytest.approx(10.0, abs=0.05)
    assert ktd.value(wait) == pytest.approx(-1.0 + 0.95 * 10.0, abs=0.1)


def test_covariance_stays_symmetric_positive_definite_over_many_random_updates() -> None:
    rng = np.random.default_rng(2)
    blocks, size = 6, 10
    n = blocks * size
    ktd = KTDSarsa(n, KTDConfig(pd_check_every=0))
    for _ in range(10_000):
        a, b = rng.integers(blocks, size=2)
        phi, next_phi = np.zeros(n), np.zeros(n)
        phi[a * size : (a + 1) * size] = rng.random(size)
        next_phi[b * size : (b + 1) * size] = rng.random(size)
        done = rng.random() < 0.2
        ktd.update(phi, rng.normal(-1.0, 3.0), None if done else next_phi)
    p = ktd.covariance
    assert np.array_equal(p, p.T)  # exactly, not just approximately
    assert np.linalg.eigvalsh(p).min() > 0.0
    assert ktd.is_positive_definite()
    assert ktd.stats == type(ktd.stats)(updates=10_000, repairs=0)


def test_covariance_stays_positive_definite_under_numerical_stress() -> None:
    # Tiny observation noise, no process noise, huge and nearly collinear features.
    rng = np.random.default_rng(3)
    config = KTDConfig(observation_noise=1e-8, process_noise=0.0, pd_check_every=1)
    ktd = KTDSarsa(20, config)
    base = rng.normal(size=20)
    for _ in range(2000):
        ktd.update(1e4 * (base + 1e-6 * rng.normal(size=20)), rng.normal())
    assert np.array_equal(ktd.covariance, ktd.covariance.T)
    assert ktd.is_positive_definite()
    assert np.all(np.isfinite(ktd.mean))


def test_an_indefinite_covariance_is_repaired_by_eigen_clipping() -> None:
    bad = np.array([[1.0, 2.0], [2.0, 1.0]])  # eigenvalues 3 and −1
    ktd = KTDSarsa(2, KTDConfig(pd_floor=1e-6), covariance=bad)
    assert ktd.is_positive_definite()
    assert ktd.stats.repairs == 1
    eigenvalues = np.linalg.eigvalsh(ktd.covariance)
    np.testing.assert_allclose(eigenvalues, [1e-6, 3.0], rtol=1e-9)
    ktd.update(np.array([1.0, 0.0]), 1.0)
    assert ktd.is_positive_definite()


def test_block_values_equal_the_dense_computation() -> None:
    rng = np.random.default_rng(4)
    blocks, size = 5, 7
    ktd = KTDSarsa(blocks * size, KTDConfig())
    for _ in range(50):
        ktd.observe(rng.normal(size=blocks * size), rng.normal())
    psi = rng.random(size)
    chosen = np.array([0, 3, 4])
    dense = np.zeros((3, blocks * size))
    for row, b in enumerate(chosen):
        dense[row, b * size : (b + 1) * size] = psi
    np.testing.assert_allclose(ktd.block_values(psi, chosen, size), ktd.values(dense), rtol=1e-12)


def test_the_belief_is_read_only_from_outside() -> None:
    ktd = KTDSarsa(2, KTDConfig())
    with pytest.raises(ValueError):
        ktd.mean[0] = 1.0
    with pytest.raises(ValueError):
        ktd.covariance[0, 0] = 1.0


def test_misuse_raises_policy_errors() -> None:
    ktd = KTDSarsa(3, KTDConfig())
    with pytest.raises(PolicyError, match="shape"):
        ktd.update(np.ones(2), 1.0)
    with pytest.raises(PolicyError, match="finite"):
        ktd.update(np.ones(3), float("nan"))
    with pytest.raises(PolicyError, match="dimension"):
        KTDSarsa(0, KTDConfig())
    with pytest.raises(PolicyError, match="NaN"):
        KTDSarsa(2, KTDConfig(), covariance=np.full((2, 2), np.nan))


@pytest.mark.parametrize(
    ("field", "value"),
    [("gamma", 1.5), ("prior_variance", 0.0), ("process_noise", -1.0), ("rbf_grid", 0),
     ("process_noise_kind", "exponential"), ("observation_noise", float("inf"))],
)
def test_config_rejects_bad_values(field: str, value: object) -> None:
    with pytest.raises(PolicyError, match=f"KTDConfig.{field}"):
        KTDConfig(**{field: value})


def test_config_round_trips_and_refuses_unknown_fields() -> None:
    config = KTDConfig(gamma=1.0, bonus_beta=5.0)
    assert KTDConfig.from_dict(config.as_dict()) == config
    with pytest.raises(PolicyError, match="unknown field"):
        KTDConfig.from_dict({"gama": 0.9})


def test_multiplicative_process_noise_inflates_the_covariance() -> None:
    ktd = KTDSarsa(2, KTDConfig(process_noise=0.1, process_noise_kind="multiplicative"))
    ktd.observe(np.zeros(2), 0.0)  # an empty observation: only the prediction step
    np.testing.assert_allclose(ktd.covariance, 11.0 * np.eye(2))
