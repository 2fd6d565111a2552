import numpy as np
import pytest

from tasktune.judge.rewards import Distances, eq6_reward, eq7_reward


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


@pytest.mark.parametrize("grasped, collided, distances, expected", [
    # the paper's eq. (6): 1 - d_ot grasped; 0 - d_hgo + d_fo on a collision; -0.3 - d_go otherwise
    (True, False, dict(d_ot=0.08), 0.92),
    (True, True, dict(d_ot=0.02, d_hgo=0.1), 0.98),
    (False, True, dict(d_hgo=0.02, d_fo=0.085), 0.065),
    (False, False, dict(d_go=0.05), -0.35),
    (True, False, dict(d_ot=2.0), 0.3),  # saturated at 0.7
    (False, True, dict(d_hgo=1.0, d_fo=0.0), -0.3),  # saturated at 0.3
    (False, False, dict(d_go=5.0), -1.0),  # saturated at 0.7
])
def test_eq6_is_the_paper_s_equation(grasped, collided, distances, expected):
    """Eq. (6) in each of its three regions, and its saturations, as the paper writes it."""
    assert eq6_reward(grasped, collided, d(**distances)) == pytest.approx(expected)


@pytest.mark.parametrize("known, d_correct, d_theoretical, expected", [
    # the paper's eq. (7): 1 - d(correct, current) in the known range, 0 - d(current, theoretical)
    # outside, both distances saturated to [0, 1]
    (True, 0.0, 0.5, 1.0),
    (True, 0.003, 0.5, 0.997),
    (True, 3.0, 0.0, 0.0),
    (False, 0.0, 0.2, -0.2),
    (False, 0.5, 0.4, -0.4),
    (False, 0.0, 3.0, -1.0),
])
def test_eq7_is_the_paper_s_equation(known, d_correct, d_theoretical, expected):
    """Eq. (7) inside and outside the known range, and its saturations, as the paper writes it."""
    assert eq7_reward(known, d_correct, d_theoretical) == pytest.approx(expected)
