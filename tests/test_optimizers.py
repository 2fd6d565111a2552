"""Every optimizer behind the same protocol: start first, bounds, determinism, progress, replay."""

import numpy as np
import pytest

from tasktune.optim.base import Trial
from tasktune.optim.registry import OPTIMIZERS, default_batch, make_optimizer
from tasktune.params import Parameter, ParameterSpace

SPACE = ParameterSpace([Parameter(f"p{i}", 0.0, -0.05, 0.05, 0.01) for i in range(3)])
TARGET = np.array([0.012, -0.008, 0.004])
START = np.array([-0.01, 0.01, 0.0])
NAMES = [n for n in OPTIMIZERS if n != "rl"]  # rl needs a trained model: tests/test_training.py


def reward(x):
    d = np.linalg.norm(np.asarray(x) - TARGET)
    return Trial(1 - d, True, False, d < 0.002, d < 0.002, d < 0.002)


def drive(opt, evaluations):
    xs = []
    while len(xs) < evaluations:
        batch = opt.ask(default_batch(opt))
        opt.tell(batch, [reward(x) for x in batch])
        xs += batch
    return xs


@pytest.mark.parametrize("name", NAMES)
def test_first_candidate_is_the_start_and_all_are_in_bounds(name):
    opt = make_optimizer(name, SPACE, START, seed=1)
    xs = drive(opt, 25)
    assert np.allclose(xs[0], START)
    assert all(np.all(x >= SPACE.low) and np.all(x <= SPACE.high) for x in xs)


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_trajectory(name):
    a = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    b = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    assert np.array_equal(np.array(a), np.array(b))


@pytest.mark.parametrize("name", NAMES)
def test_improves_on_the_start(name):
    opt = make_optimizer(name, SPACE, START, seed=2)
    drive(opt, 60)
    _, best = opt.best
    assert best.reward > reward(START).reward + 0.005


@pytest.mark.parametrize("name", ["hill-climb", "cma", "tpe"])
def test_state_replays_into_a_fresh_optimizer(name):
    first = make_optimizer(name, SPACE, START, seed=4)
    drive(first, 12)
    state = first.state()
    second = make_optimizer(name, SPACE, START, seed=4)
    second.restore([(x, Trial.from_dict(t)) for x, t in state["history"]], batch=default_batch(second))
    assert np.array_equal(first.best[0], second.best[0])
    nxt_a, nxt_b = first.ask(1), second.ask(1)
    assert np.array_equal(nxt_a[0], nxt_b[0])


def test_replay_refuses_a_history_the_optimizer_did_not_produce():
    from tasktune.optim.base import ReplayMismatch

    first = make_optimizer("hill-climb", SPACE, START, seed=4)
    drive(first, 5)
    history = [(x, Trial.from_dict(t)) for x, t in first.state()["history"]]
    history[2] = (np.asarray(history[2][0]) + 0.001, history[2][1])
    with pytest.raises(ReplayMismatch, match="recorded candidate 3"):
        make_optimizer("hill-climb", SPACE, START, seed=4).restore(history)
