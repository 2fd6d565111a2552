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


@pytest.mark.parametrize("grasped, collided, horizontal, vertical, expected", [
    (True, False, 0.0, 0.0, 1.0),  # seated on the axis
    (True, False, 0.01, 0.043, 1.0 - 0.043 - 0.01 ** 2 / 0.01),  # 1 cm off, on the rim 4.3 cm above the floor
    (True, False, 0.005, 0.043, 1.0 - 0.043 - 0.005 ** 2 / 0.01),  # half as far: a quarter of the penalty
    (False, False, 0.0, 0.0, -0.3 - 0.2),  # not held: eq. (6)'s own value (d_go 0.2)
])
def test_a_quadratic_model_s_place_stage_is_told_the_horizontal_distance_squared(grasped, collided, horizontal,
                                                                                 vertical, expected):
    """1 - vertical - horizontal^2 / 1 cm (eq. (6)'s horizontal distance at 1 cm), written out; what is
    not held keeps eq. (6)."""
    from tasktune.judge.rewards import place_reward

    d = Distances.saturated(0.2, 0.1, 0.05, horizontal + vertical)
    assert place_reward(grasped, collided, d, horizontal, vertical) == pytest.approx(expected, abs=1e-12)


def test_the_squared_place_reward_is_told_only_to_a_quadratic_model_and_only_past_the_pick():
    """And each squared reward is told with its curvature, which a model-based step relies on."""
    from tasktune.optim.base import Trial
    from tasktune.optim.registry import make_optimizer
    from tasktune.spec.loader import load_task

    trial = Trial(reward=0.95, grasped=True, collided=False, centered=False, inserted=False, success=False,
                  grasp_reward=0.99, place_reward=0.9)
    assert trial.as_seen_by("success", quadratic=True).reward == 0.9
    assert trial.as_seen_by("success").reward == 0.95  # the hill climber, CMA-ES, ...: eq. (6)
    assert trial.as_seen_by("aligned", quadratic=True).reward == 0.99  # a pick stage: its grasp
    # with the squared rewards' curvature per m^2 of horizontal distance, read off their formulas: 1/0.3, 1/1 cm
    assert trial.as_seen_by("aligned").curvature == pytest.approx(1 / 0.3)
    assert trial.as_seen_by("success", quadratic=True).curvature == pytest.approx(1 / 0.01)
    assert trial.as_seen_by("success").curvature is None and "curvature" not in trial.as_dict()
    assert Trial.from_dict(trial.as_dict()).place_reward == 0.9  # a resumed run tells it the same
    space = load_task("peg-in-hole").space
    kinds = {name: make_optimizer(name, space, space.to_vector(space.defaults), 0).fits_quadratic
             for name in ("bobyqa", "bobyqa-linear", "hill-climb", "cma")}
    assert kinds == {"bobyqa": True, "bobyqa-linear": False, "hill-climb": False, "cma": False}
