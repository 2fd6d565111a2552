import numpy as np
import pytest

from tasktune.rewards import Distances, eq6_reward, eq7_reward


def d(d_go=0.0, d_hgo=0.0, d_fo=0.0, d_ot=0.0):
    return Distances.saturated(d_go, d_hgo, d_fo, d_ot)


@pytest.mark.parametrize("value", np.linspace(0, 2, 21))
def test_eq6_regions_hold_for_any_distance(value):
    assert 0.3 <= eq6_reward(True, False, d(d_ot=value)) <= 1.0
    assert 0.3 <= eq6_reward(True, True, d(d_ot=value)) <= 1.0  # grasped takes precedence
    assert -0.3 <= eq6_reward(False, True, d(d_hgo=value, d_fo=value)) <= 0.3
    assert -1.0 <= eq6_reward(False, False, d(d_go=value)) <= -0.3


def test_eq6_is_monotone_in_its_distances():
    grasped = [eq6_reward(True, False, d(d_ot=x)) for x in np.linspace(0, 0.7, 8)]
    assert all(a > b for a, b in zip(grasped, grasped[1:]))
    collision_h = [eq6_reward(False, True, d(d_hgo=x, d_fo=0.1)) for x in np.linspace(0, 0.3, 7)]
    assert all(a > b for a, b in zip(collision_h, collision_h[1:]))
    collision_f = [eq6_reward(False, True, d(d_hgo=0.05, d_fo=x)) for x in np.linspace(0, 0.3, 7)]
    assert all(a < b for a, b in zip(collision_f, collision_f[1:]))
    missed = [eq6_reward(False, False, d(d_go=x)) for x in np.linspace(0, 0.7, 8)]
    assert all(a > b for a, b in zip(missed, missed[1:]))


def test_distances_saturate_at_the_papers_limits():
    s = Distances.saturated(5, 5, 5, 5)
    assert (s.d_go, s.d_hgo, s.d_fo, s.d_ot) == (0.7, 0.3, 0.3, 0.7)
    assert Distances.saturated(np.inf, np.inf, -1, 0).d_go == 0.7


def test_eq7_regions():
    assert eq7_reward(True, 0.0, 0.5) == 1.0
    assert 0.0 <= eq7_reward(True, 3.0, 0.0) <= 1.0
    assert -1.0 <= eq7_reward(False, 0.0, 3.0) <= 0.0
    assert eq7_reward(False, 0.0, 0.2) > eq7_reward(False, 0.0, 0.4)
