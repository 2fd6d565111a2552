"""The TOF hill climber's equations pinned on hand-made inputs."""

import numpy as np
import pytest

from tasktune.optim.base import Trial
from tasktune.optim.hill_climb import (
    DECREASE, INCREASE, KEEP, HillClimber, modify_parameters, select_actions, update_probabilities,
)
from tasktune.params import Parameter, ParameterSpace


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


def test_algorithm1_on_a_reward_sequence():
    hc = HillClimber(space(), [0.0, 0.0], seed=3, min_probability=0.0)
    xs = run(hc, [0.1, 0.5, 0.2, 0.3])
    # k=1 improved over R_o=0.1: the performed actions get P = P*0 + 1 = 1; the others stay 1/3
    # the best moves to x1 (0.5); x2 and x3 are drawn around x1, not around x0
    assert hc.k == 3
    assert np.allclose(hc.p_best, xs[1])
    for x in xs[2:]:
        assert np.all(np.abs(x - xs[1]) <= 0.1 + 1e-12)
    # k=3 (reward 0.3 > previous 0.2) raised the performed actions by 1/3
    assert hc.r_previous == 0.3 and hc.r_best == 0.5


def test_eq5_weights_follow_the_iteration_number():
    hc = HillClimber(space(1), [0.0], seed=0, min_probability=0.0)
    run(hc, [0.0])  # the start, k = 0
    before = hc.probabilities.copy()
    (x,) = hc.ask(1)
    action = hc._moves[0][0]
    hc.tell([x], [trial(1.0)])  # k = 1, improved: P = P * 0 + 1
    assert hc.probabilities[0, action] == pytest.approx(1.0)
    (x,) = hc.ask(1)
    action2 = hc._moves[0][0]
    previous = hc.probabilities[0, action2]
    hc.tell([x], [trial(0.5)])  # k = 2, worse than the previous reward: P = P * 1/2
    assert hc.probabilities[0, action2] == pytest.approx(previous * 0.5)
    assert before.shape == (1, 3)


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
