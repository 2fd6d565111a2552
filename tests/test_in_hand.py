"""The in-hand recordings (rl/in_hand.py): the grasp and the insertion realised by the commanded
parameters, the insertion recorded at nine holds of the peg along the pads, and the whole peg-in-hole
read through them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tasktune.rl.registration  # noqa: F401
from tasktune.rl.baselines import NearestRecordedPolicy
from tasktune.rl.in_hand import HOLDS, InHand

from cli_helpers import assert_one_line_error, json_output, tasktune as run_cli


@pytest.fixture(scope="module")
def held():
    return InHand("peg-in-hole", held=True)


@pytest.mark.parametrize("hold", [-0.012, 0.008, 0.016])
def test_a_peg_held_off_centre_inserts_where_the_hole_is_moved_the_same_way(held, hold):
    """Physics, from the shipped member: with the peg grasped `hold` off-centre along the pads, the
    recorded insertions succeed with the hole that far the same way (their centre within 1 mm of it along
    the pads, 1.5 mm across),
    and not with the hole where the centred peg went in."""
    member = held.held[hold]
    points = member.grid.offsets()[member.outcomes["success"].reshape(-1)]
    assert len(points) >= 4
    centre = points.mean(axis=0)
    assert abs(centre[0] - hold) < 0.001 and abs(centre[1]) < 0.0015  # across the pads it tilts a little
    assert not member.outcome(np.zeros(2), "success")
    assert held.inserts(hold, np.zeros(2))  # relative offset zero: the in-hand rule


def test_between_two_holds_the_insertion_is_their_linear_blend(held):
    relative = np.array([0.0013, -0.0021])
    exact = held.insertion_lookup(0.004, relative).histories["insertion"]
    assert np.array_equal(exact, held.held[0.004](relative + [0.004, 0.0]).histories["insertion"])
    lo = held.held[0.004](relative + [0.004, 0.0]).histories["insertion"]
    hi = held.held[0.008](relative + [0.008, 0.0]).histories["insertion"]
    assert np.allclose(held.insertion_lookup(0.007, relative).histories["insertion"], 0.25 * lo + 0.75 * hi)
    assert not np.allclose(lo, hi)  # the hold changes the history: the family is not one recording eight times
    beyond = held.insertion_lookup(0.030, relative).histories["insertion"]
    assert np.array_equal(beyond, held.held[HOLDS[-1]](relative + [HOLDS[-1], 0.0]).histories["insertion"])


def test_without_the_family_the_composed_insertion_is_the_centred_recording():
    centred = InHand("peg-in-hole")
    relative = np.array([0.003, 0.001])
    assert list(centred.held) == [0.0]
    assert np.array_equal(centred.insertion_lookup(0.011, relative).histories["insertion"],
                          centred.insertion(relative).histories["insertion"])


def test_in_pybullet_a_commanded_grasp_offset_is_read_through_the_commanded_grasp_recording():
    """Whole peg-in-holes in PyBullet with a grasp offset commanded through the parameters (as a programming
    error is): read through the shipped grasp recording, which moves the peg instead, the nearest recorded
    grasp is 5 mm off in the median of these 12; through the family's commanded one, 2 mm."""
    rng = np.random.default_rng(3)
    cases = [rng.uniform(-0.012, 0.012, 2).round(3) for _ in range(12)]
    errors = {}
    for source in ("composed", "in-hand"):
        env = gym.make("tasktune/PegInHoleForcesSim-v0", vision_error=False, source=source)
        policy, u = NearestRecordedPolicy(env), env.unwrapped
        columns, offsets, features = policy.tables[0]
        found = []
        for grasp in cases:
            whole = InHand.join(grasp, np.zeros(2))
            params = {k: u.space.defaults[k] + v for k, v in zip(("grasp.x", "grasp.y", "insert.x", "insert.y"), whole)}
            obs, info = env.reset(seed=0, options={"params": params, "errors": {}})
            nearest = offsets[np.argmin(((features - u.observed_features(obs)[columns]) ** 2).sum(axis=1))]
            found.append(np.abs(nearest - info["offset"][:2]).max())
        env.close()
        errors[source] = float(np.median(found))
    assert errors["in-hand"] <= 0.0025, errors
    assert errors["composed"] >= 2 * errors["in-hand"], errors


def test_the_in_hand_environment_passes_the_checker_and_its_lookup_succeeds():
    from gymnasium.utils.env_checker import check_env

    from tasktune.rl.evaluate import evaluate_agent

    env = gym.make("tasktune/PegInHoleForces-v0", vision_error=True, source="in-hand")
    check_env(env.unwrapped, skip_render_check=True)
    result = evaluate_agent(NearestRecordedPolicy(env), "tasktune/PegInHoleForces-v0",
                            {"vision_error": True, "source": "in-hand"}, 20, 30, 7)
    assert result["success_rate"] >= 0.9 and result["required_steps_median"] <= 4
    assert "insertion-held+16mm.h5" in env.unwrapped.simulation_cost()["source"]


def test_the_family_cannot_be_resumed_or_overridden_by_hand(tmp_path):
    for extra in (["--resume", str(tmp_path / "x.h5")], ["--set", "grasp.x=0.001"]):
        assert_one_line_error(run_cli("record", "in-hand", "--out", str(tmp_path), *extra),
                              "in-hand: its members are fixed")


def test_a_complete_family_is_left_alone(tmp_path):
    import shutil

    from tasktune.rl.in_hand import family_dir

    for path in family_dir("peg-in-hole").glob("*.h5"):
        shutil.copy(path, tmp_path / path.name)
    report = json_output(run_cli("record", "in-hand", "--out", str(tmp_path), "--json"))
    assert [r["executed"] for r in report["recordings"]] == [0] * (1 + len(HOLDS))
    assert all(r["complete"] for r in report["recordings"])
