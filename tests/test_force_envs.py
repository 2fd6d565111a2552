"""The force environments (eq. 7): the shipped recordings by default, another by `recording=`, the
fictitious env equal to its PyBullet twin where it was recorded, and eq. (7)'s two regions."""

import json
from pathlib import Path

import gymnasium as gym
import h5py
import numpy as np
import pytest

import tasktune
from tasktune.errors import TaskTuneError
from tasktune.rl.force_envs import REWARD_OFFSET, shipped_recording

ROOT = Path(__file__).parents[1]

FORCE_IDS = ["tasktune/GraspForces-v0", "tasktune/InsertionForces-v0", "tasktune/PegInHoleForces-v0"]
AT_NOMINAL = {"insert.x": 0.0, "insert.y": 0.0}


def test_the_force_ids_and_their_twins_are_registered_and_use_the_shipped_recordings():
    for env_id in FORCE_IDS:
        assert env_id in tasktune.ENV_IDS
        twin = env_id.replace("Forces-v0", "ForcesSim-v0")
        assert twin in tasktune.ENV_IDS
        env = gym.make(env_id)
        assert env.unwrapped.recording == shipped_recording("peg-in-hole", env.unwrapped.kind)
        assert gym.make(twin).observation_space == env.observation_space
        env.close()


def test_another_recording_is_selected_and_a_wrong_one_refused(tmp_path):
    grasp = shipped_recording("peg-in-hole", "grasp")
    env = gym.make("tasktune/InsertionForces-v0", recording=shipped_recording("peg-in-hole", "insertion"))
    assert env.unwrapped.field.header.kind == "insertion"
    with pytest.raises(TaskTuneError, match="a 'grasp' recording, this environment needs a 'insertion' one"):
        gym.make("tasktune/InsertionForces-v0", recording=grasp)
    with pytest.raises(TaskTuneError, match="no such recording"):
        gym.make("tasktune/InsertionForces-v0", recording=tmp_path / "missing.h5")
    broken = tmp_path / "broken.h5"
    broken.write_bytes(b"\x89HDF\r\n garbage")
    with pytest.raises(TaskTuneError, match="not a readable HDF5 recording"):
        gym.make("tasktune/InsertionForces-v0", recording=broken)


@pytest.mark.parametrize("error", [(0.0005, 0.0005), (0.0055, -0.0045), (-0.0125, 0.0075)])
def test_the_fictitious_env_is_its_twin_at_recorded_offsets(error):
    """Without noise and at a grid point, the interpolated history is the one PyBullet measures."""
    fictitious = gym.make("tasktune/InsertionForces-v0", force_noise=None)
    twin = gym.make("tasktune/InsertionForcesSim-v0")
    options = {"params": AT_NOMINAL, "errors": {"hole": error}}
    for env in (fictitious, twin):
        env.reset(seed=0, options=options)
    a, b = fictitious.step(np.zeros(2)), twin.step(np.zeros(2))
    assert np.allclose(a[0], b[0], atol=0.02)  # float16 storage
    assert a[2] == b[2] and a[1] == pytest.approx(b[1])
    assert a[4]["offset"] == pytest.approx(list(error))
    twin.close()


def correct_position(recording: Path) -> np.ndarray:
    """Where the insertion truly succeeds, read from the recording itself: the mean offset of the grid
    points whose execution succeeded (the README: the correct position is the centre of the recorded
    successes), independent of the environment's own fields."""
    with h5py.File(recording, "r") as f:
        return f["offsets"][...][f["outcome/success"][...]].mean(axis=0)


def eq7(in_known_range: bool, d_correct: float, d_theoretical: float) -> float:
    """Eq. (7) of the paper, distances saturated to [0, 1] m."""
    return 1 - min(d_correct, 1.0) if in_known_range else 0.0 - min(d_theoretical, 1.0)


def test_eq7_inside_and_outside_the_known_range():
    """Inside the recorded area: 1 - d(current, correct), the current position being the hole's given
    error (detected minus true: the nominal parameters land that far off the true hole); outside: 0 -
    d(current, theoretical), the theoretical position the correct one were the hole where detected."""
    correct = correct_position(shipped_recording("peg-in-hole", "insertion"))
    assert np.linalg.norm(correct) < 0.001  # a round peg held centred succeeds about the nominal insertion
    env = gym.make("tasktune/InsertionForces-v0")
    error = np.array([0.0005, 0.0005])
    env.reset(seed=0, options={"params": AT_NOMINAL, "errors": {"hole": tuple(error)}})
    _, reward, terminated, _, info = env.step(np.zeros(2))
    assert info["offset"] == pytest.approx(error.tolist())
    assert info["in_known_range"] and terminated and info["is_success"]
    assert info["eq7"] == pytest.approx(eq7(True, np.linalg.norm(error - correct), 0.0))
    assert reward == pytest.approx(info["eq7"] + REWARD_OFFSET)
    env.reset(seed=0, options={"params": {"insert.x": 0.03, "insert.y": 0.0}, "errors": {"hole": (0.0, 0.0)}})
    _, reward, terminated, _, info = env.step(np.zeros(2))
    assert not info["in_known_range"] and not terminated  # 3 cm off: beyond the +-2 cm grid
    assert info["eq7"] == pytest.approx(eq7(False, 0.0, np.linalg.norm(np.array([0.03, 0.0]) - correct)))
    assert reward == pytest.approx(info["eq7"] + REWARD_OFFSET)
    observation = env.unwrapped.observe()
    assert not np.any(observation[5:])  # no history outside the recorded area
    # the true hole 4 cm to -x: the parameters land (0, 4 cm) off it, outside; the theoretical position
    # ignores where the hole truly is, so the distance is from the nominal: 4 cm on each axis
    env.reset(seed=0, options={"params": {"insert.x": 0.04, "insert.y": 0.04}, "errors": {"hole": (-0.04, 0.0)}})
    _, _, _, _, info = env.step(np.zeros(2))
    assert info["offset"] == pytest.approx([0.0, 0.04]) and info["in_known_range"] is False
    assert info["eq7"] == pytest.approx(eq7(False, 0.0, np.linalg.norm(np.array([0.04, 0.04]) - correct)))


def test_distance_unit_scales_the_trained_reward_and_keeps_the_paper_s_in_info():
    """In centimetres, 3 mm from success costs 0.3 of the reward instead of 0.003."""
    correct = correct_position(shipped_recording("peg-in-hole", "insertion"))
    options = {"params": AT_NOMINAL, "errors": {"hole": (0.003, 0.0)}}
    steps = {}
    for unit in (1.0, 0.01):
        env = gym.make("tasktune/InsertionForces-v0", distance_unit=unit)
        env.reset(seed=0, options=options)
        steps[unit] = env.step(np.zeros(2))
    distance = np.linalg.norm(np.array([0.003, 0.0]) - correct)
    assert 0.002 < distance < 0.004 and steps[1.0][4]["in_known_range"]
    assert steps[1.0][4]["eq7"] == steps[0.01][4]["eq7"] == pytest.approx(1 - distance)
    assert steps[1.0][1] == pytest.approx(1 - distance + REWARD_OFFSET)
    assert steps[0.01][1] == pytest.approx(1 - distance / 0.01 + REWARD_OFFSET)
    with pytest.raises(ValueError, match="distance_unit"):
        gym.make("tasktune/InsertionForces-v0", distance_unit=0)


def test_success_level_judges_success_only_well_inside_the_recorded_region():
    """Half a grid step beyond the last recorded success counts under the nearest-point rule, not
    with success_level 0.75; the region's middle counts under both."""
    nearest = gym.make("tasktune/LidInsertionForces-v0").unwrapped
    inside = gym.make("tasktune/LidInsertionForces-v0", success_level=0.75).unwrapped
    field = nearest.field
    step = field.grid.span / field.grid.points
    successes = field.grid.values[np.argwhere(field.outcomes["success"])]
    edge = successes[np.argmax(successes[:, 1])]  # the recorded success furthest along +y
    beyond = edge + np.array([0.0, 0.4 * step])
    assert not field.outcome(edge + np.array([0.0, step]))  # the next grid point failed
    assert nearest.recorded_success(beyond) and not inside.recorded_success(beyond)
    assert 0.5 < field.outcome_level(beyond) < 0.75
    assert nearest.recorded_success(edge) and inside.recorded_success(edge - np.array([0.0, 0.1 * step]))
    with pytest.raises(ValueError, match="success_level"):
        gym.make("tasktune/LidInsertionForces-v0", success_level=1.5)


def test_episodes_start_inside_the_recorded_area_and_depend_on_the_seed():
    """Every episode's first offset lies within the grid the recording covers (read from the file: its
    outermost recorded offsets), and the seed decides it."""
    with h5py.File(shipped_recording("peg-in-hole", "peg-in-hole"), "r") as f:
        recorded = np.abs(f["offsets"][...]).max(axis=0)
    env = gym.make("tasktune/PegInHoleForces-v0")
    offsets = []
    for seed in range(30):
        _, info = env.reset(seed=seed)
        offsets.append(info["offset"])
        assert np.all(np.abs(info["offset"]) <= recorded + 1e-12), info["offset"]
    assert len({tuple(np.round(o, 6)) for o in offsets}) == 30
    assert np.max(np.abs(offsets)) > 0.01  # programming plus vision errors, not a point


def test_a_force_model_s_required_steps_count_the_first_execution():
    """An oracle that moves straight to the correct position succeeds at its first step: that is two
    executions (the programmed parameters, then the correction), as an optimizer would count them."""
    from tasktune.rl.evaluate import evaluate_agent

    reference = gym.make("tasktune/InsertionForces-v0").unwrapped

    class Oracle:
        observation_space = reference.observation_space

        def __init__(self):
            self.episode = -1

        def predict(self, observation, deterministic=True):
            self.episode += 1
            reference.reset(seed=100 + self.episode)
            return -reference.offset() / reference.space.delta_max, None

    report = evaluate_agent(Oracle(), "tasktune/InsertionForces-v0", {}, 20, episodes=5, seed=100)
    assert report["success_rate"] == 1.0
    assert report["required_steps_median"] == 2 and report["required_steps_max"] == 2


def test_a_force_model_optimizes_the_insertion_from_the_forces_it_measures(tmp_path):
    """The shipped insertion model, as the place stage's warm start: it reads each execution's wrist
    forces (logged with it) and brings a 4 mm insertion error and a 3 mm vision error to success."""
    import json
    from pathlib import Path

    from cli_helpers import json_output, tasktune_here

    model = Path(__file__).resolve().parents[1] / "models" / "insertion-forces"
    out = json_output(tasktune_here("optimize", "--action-model", f"object_peg_in_hole={model}", "--seed", "5",
                                    "--vision-error", "0.003,0", "--programming-error", "insert.y=0.004",
                                    "--budget", "20", "--out", str(tmp_path / "run"), "--json"))
    assert out["success"] and out["executions"] <= 8
    records = [json.loads(line) for line in (tmp_path / "run" / "runlog.jsonl").read_text().splitlines()[1:]]
    by_model = [r for r in records if r["optimizer"] == "rl"]
    assert by_model and all(len(r["trial"]["forces"]["insertion"][0]) == 64 for r in by_model)
    assert all("forces" not in r["trial"] for r in records if r["optimizer"] != "rl")


def test_a_model_s_own_settings_make_its_pybullet_twin():
    """The shipped peg-in-hole forces model trains on the in-hand recordings (the peg held off-centre too);
    its twin takes the same settings (and measures its own histories), as `tasktune evaluate --sim` needs,
    and its data.json credits the recordings that env learns from."""
    from tasktune.rl.evaluate import load_config, sim_twin

    directory = ROOT / "models" / "peg-in-hole-forces"
    config = load_config(directory)
    env = gym.make(sim_twin(config.env_id), **config.env_kwargs)
    fictitious = gym.make(config.env_id, **config.env_kwargs)
    assert env.unwrapped.source == config.env_kwargs["source"] == "in-hand"
    assert env.observation_space == fictitious.observation_space
    assert json.loads((directory / "data.json").read_text()) == fictitious.unwrapped.simulation_cost()
    env.close()
    fictitious.close()
    with pytest.raises(ValueError, match="source"):
        gym.make(sim_twin(config.env_id), source="elsewhere")


@pytest.mark.parametrize("source, used", [("composed", ["grasp", "insertion"]),
                                          ("joint", ["peg-in-hole", "grasp", "insertion"])])
def test_a_model_is_credited_with_the_recordings_it_learned_from(source, used):
    """Peg-in-hole forces is judged by the grasp and insertion recordings whatever its source; composed, it
    also feels through them and the joint recording only bounds its range (its data.json said otherwise)."""
    env = gym.make("tasktune/PegInHoleForces-v0", source=source)
    cost = env.unwrapped.simulation_cost()
    env.close()
    fields = [h5py.File(shipped_recording("peg-in-hole", kind), "r") for kind in used]
    try:
        expected = sum(float(f["wall_time"][...].sum()) for f in fields)
    finally:
        for f in fields:
            f.close()
    assert cost["simulation_time_s"] == pytest.approx(expected, abs=0.05)
    assert [k for k in ("peg-in-hole-peg-in-hole", "peg-in-hole-grasp", "peg-in-hole-insertion")
            if f"{k}.h5" in cost["source"]] == [f"peg-in-hole-{k}" for k in used]


def test_histories_are_resampled_as_np_interp_resamples_them_bit_for_bit_one_or_many_at_a_time():
    """The features of a whole recording are computed at once (the lookup's table, the difficulty's):
    each row must be what np.interp gives for that history alone, to the bit, or the lookup and every
    model trained from its demonstrations would change."""
    from tasktune.forces.field import ForceField
    from tasktune.rl.force_envs import HISTORY_LENGTH, resampled, wrench_features

    def one(history, samples):
        at, t = np.linspace(0.0, 1.0, samples), np.linspace(0.0, 1.0, len(history))
        return np.stack([np.interp(at, t, history[:, k]) for k in range(history.shape[1])], axis=1)

    rng = np.random.default_rng(0)
    for length in (1, 2, 3, 16, 17, 50, 64, 257):
        for samples in (1, 2, 16, 33):
            batch = rng.normal(size=(5, length, 6)) * rng.choice([1e-3, 1.0, 1e3])
            assert all(np.array_equal(resampled(batch, samples)[i], one(batch[i], samples)) for i in range(5))
    field = ForceField(shipped_recording("peg-in-hole", "insertion"))
    offsets = field.grid.offsets()[::37]
    many = wrench_features(field, *field.at(offsets), HISTORY_LENGTH)
    for row, offset in zip(many, offsets):
        look = field(offset)
        assert np.array_equal(row, wrench_features(field, look.histories, look.durations, HISTORY_LENGTH))
    assert many.shape == (len(offsets), 6 * HISTORY_LENGTH + 1) and np.abs(many).max() > 1  # real forces
