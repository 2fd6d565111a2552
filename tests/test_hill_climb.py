"""The TOF hill climber's equations pinned on hand-made inputs."""

import numpy as np
import pytest

from tasktune.optim.base import Trial
from tasktune.optim.hill_climb import (
    DECREASE, INCREASE, KEEP, HillClimber, modify_parameters, select_actions, update_probabilities,
)
from tasktune.spec.params import Parameter, ParameterSpace


def trial(reward):
    return Trial(reward, False, False, False, False, False)


def test_eq2_to_4_select_by_cumulative_probability():
    p = np.array([[0.2, 0.5, 0.3], [0.2, 0.5, 0.3], [0.2, 0.5, 0.3], [1.0, 1.0, 2.0]])
    # r_v = draw * P_s: 0.1 < 0.2 increase; 0.3 in [0.2, 0.7) keep; 0.9 > 0.7 decrease; 0.3*4=1.2 keep
    actions = select_actions(p, np.array([0.1, 0.3, 0.9, 0.3]))
    assert actions.tolist() == [INCREASE, KEEP, DECREASE, KEEP]


def test_eq1_moves_from_the_best_by_delta_max_times_rand():
    best = np.array([1.0, 1.0, 1.0])
    moved = modify_parameters(best, np.array([INCREASE, KEEP, DECREASE]), np.array([0.1, 0.1, 0.2]),
                              np.array([0.5, 0.9, 0.25]))
    assert moved == pytest.approx([1.05, 1.0, 0.95])


def test_eq5_raises_on_improvement_and_lowers_otherwise_with_weight_1_over_k():
    p = np.full((2, 3), 1 / 3)
    actions = np.array([INCREASE, DECREASE])
    up = update_probabilities(p, actions, improved=True, weight=1 / 4)  # k = 4
    assert up[0, INCREASE] == pytest.approx(1 / 3 * 3 / 4 + 1 / 4)
    assert up[1, DECREASE] == pytest.approx(1 / 3 * 3 / 4 + 1 / 4)
    assert up[0, KEEP] == pytest.approx(1 / 3)  # actions not performed are untouched
    down = update_probabilities(p, actions, improved=False, weight=1 / 4)
    assert down[0, INCREASE] == pytest.approx(1 / 3 * 3 / 4)


def space(n=2):
    return ParameterSpace([Parameter(f"p{i}", 0.0, -1.0, 1.0, 0.1) for i in range(n)])


def run(optimizer, rewards):
    xs = []
    for r in rewards:
        (x,) = optimizer.ask(1)
        optimizer.tell([x], [trial(r)])
        xs.append(x)
    return xs


def test_algorithm1_golden_trajectory_through_ask_and_tell():
    """Eqs. (1)-(5) computed by hand on a scripted reward sequence, with the draws the optimizer makes
    (per iteration: rand[0:1] per parameter for eq. 3, then rand[0:1] per parameter for eq. 1)."""
    delta, start, seed = 0.1, np.array([0.0, 0.0]), 3
    rewards = [0.1, 0.5, 0.2, 0.3, 0.6, 0.4]  # the first is the start's
    draws = np.random.default_rng(seed)
    p = [[1 / 3, 1 / 3, 1 / 3] for _ in range(2)]  # P(v_i), P(v_eq), P(v_d) per parameter
    p_best, r_best, r_o = start.copy(), rewards[0], rewards[0]
    expected = [start.copy()]
    for k, reward in enumerate(rewards[1:], start=1):
        r_select, r_step = draws.random(2), draws.random(2)
        x, chosen = p_best.copy(), []
        for j in range(2):
            r_v = r_select[j] * (p[j][0] + p[j][1] + p[j][2])  # eqs. (3)-(4)
            v = 0 if r_v < p[j][0] else (1 if r_v < p[j][0] + p[j][1] else 2)  # eq. (2)
            x[j] = p_best[j] + {0: delta * r_step[j], 1: 0.0, 2: -delta * r_step[j]}[v]  # eq. (1)
            chosen.append(v)
        expected.append(x)
        for j, v in enumerate(chosen):  # eq. (5) on the performed actions
            p[j][v] = p[j][v] * (k - 1) / k + (1 / k if reward > r_o else 0.0)
        if reward > r_best:
            p_best, r_best = x.copy(), reward
        r_o = reward

    hc = HillClimber(space(), start, seed=seed, min_probability=0.0)
    proposed = []
    for reward in rewards:
        (x,) = hc.ask(1)
        hc.tell([x], [trial(reward)])
        proposed.append(x)
    assert np.allclose(proposed, expected, rtol=0, atol=1e-15)
    assert np.allclose(hc.probabilities, p, rtol=0, atol=1e-15)
    assert np.array_equal(hc.p_best, p_best) and hc.r_best == 0.6 and hc.k == 5
    assert len({tuple(np.round(x, 9)) for x in proposed}) > 3  # it moved


def test_recency_variant_uses_a_constant_weight():
    hc = HillClimber(space(1), [0.0], seed=0, recency=True, alpha=0.25, min_probability=0.0)
    run(hc, [0.0])
    for reward in [1.0, 2.0, 3.0]:  # always improving: P <- 0.75 P + 0.25
        (x,) = hc.ask(1)
        action = hc._moves[0][0]
        previous = hc.probabilities[0, action]
        hc.tell([x], [trial(reward)])
        assert hc.probabilities[0, action] == pytest.approx(0.75 * previous + 0.25)


def test_adaptive_variant_grows_on_success_and_shrinks_on_failure():
    hc = HillClimber(space(), [0.0, 0.0], seed=0, adaptive=True, grow=2.0, shrink=0.5, min_scale=0.1)
    run(hc, [0.0, 1.0])
    assert hc.scale == 2.0
    run(hc, [0.5, 0.5, 0.5, 0.5, 0.5])
    assert hc.scale == pytest.approx(0.1)  # floored at min_scale


def test_probabilities_never_reach_zero():
    hc = HillClimber(space(), [0.0, 0.0], seed=1, min_probability=0.05)
    run(hc, [1.0] + [0.0] * 30)
    assert hc.probabilities.min() >= 0.05
