"""Every optimizer behind the same protocol: start first, bounds, determinism, progress."""

from pathlib import Path

import numpy as np
import pytest

from tasktune.optim import registry
from tasktune.optim.base import Trial
from tasktune.optim.bobyqa import BOBYQA
from tasktune.optim.registry import make_optimizer, planned_batch
from tasktune.spec.params import Parameter, ParameterSpace

SPACE = ParameterSpace([Parameter(f"p{i}", 0.0, -0.05, 0.05, 0.01) for i in range(3)])
TARGET = np.array([0.012, -0.008, 0.004])
START = np.array([-0.01, 0.01, 0.0])
# rl needs a model (test_training.py); the programmed parameters propose once (tested below)
NAMES = [n for n in registry.names() if not registry.required_options(n) and n != "programmed"]


def reward(x):
    d = np.linalg.norm(np.asarray(x) - TARGET)
    return Trial(1 - d, True, False, d < 0.002, d < 0.002, d < 0.002)


def drive(opt, evaluations, objective=reward):
    xs = []
    while len(xs) < evaluations:
        batch = opt.ask(planned_batch(opt, None))
        opt.tell(batch, [objective(x) for x in batch])
        xs += batch
    return xs


def test_the_registry_lists_builtins_and_the_rl_plugin_without_importing_it():
    assert {"hill-climb", "cma", "bobyqa", "tpe", "gp", "random"} <= set(NAMES)
    assert "rl" in registry.names() and registry.required_options("rl") == ("model",)
    assert registry.default_mode("rl") == "joint" and registry.default_mode("bobyqa") == "stages"


def test_a_loaded_plugin_is_listed_once():
    """Once a plugin's optimizer has been asked for (and so registered), the list still names it once (it
    named `rl` twice, in `tasktune optimizers` and in every "known: ..." of an error, in a process that
    had loaded it)."""
    registry.factory("rl")
    assert registry.names().count("rl") == 1


@pytest.mark.parametrize("name", NAMES)
def test_first_candidate_is_the_start_and_all_are_in_bounds(name):
    opt = make_optimizer(name, SPACE, START, seed=1)
    xs = drive(opt, 25)
    assert np.allclose(xs[0], START)
    assert all(np.all(x >= SPACE.low) and np.all(x <= SPACE.high) for x in xs)


# Methods whose eq. (1) step from p_best ignores the bounds: started on a corner with the optimum past
# it, they propose beyond it (the others sample inside their own box: Optuna, Py-BOBYQA, cma, random)
STEPS_PAST_THE_BOUNDS = [n for n in NAMES if n.startswith("hill-climb")]


@pytest.mark.parametrize("name", NAMES)
def test_a_proposal_outside_the_bounds_is_clipped_and_named(name):
    """Started in a corner with the optimum outside it: every raw proposal (what the method's own `_ask`
    returned, recorded ask by ask) comes back clipped to the bounds, and `last_clipped` names exactly
    the parameters that were outside. The first ask is the start itself, unclipped and unnamed. A
    method that steps past the bounds must have been clipped at least once (else this checked nothing)."""
    corner = SPACE.high.copy()
    opt = make_optimizer(name, SPACE, corner, seed=3)
    raw_proposals = []
    original = opt._ask

    def recording_ask(n):
        out = original(n)
        raw_proposals.append([np.asarray(x, dtype=float).copy() for x in out])
        return out

    opt._ask = recording_ask
    beyond = lambda x: Trial(float(np.sum(x)), True, False, False, False, False)  # noqa: E731 - better past the bound
    named = 0
    for k in range(30):
        asked_before = len(raw_proposals)
        batch = opt.ask(planned_batch(opt, None))
        if k == 0:  # the programmed parameters, as given
            assert len(raw_proposals) == asked_before and len(batch) == 1
            assert np.array_equal(batch[0], corner) and opt.last_clipped == [[]]
        else:
            assert len(raw_proposals) == asked_before + 1, "ask() proposed without the method's _ask"
            raws = raw_proposals[-1]
            assert len(raws) == len(batch) == len(opt.last_clipped)
            for x, raw, names in zip(batch, raws, opt.last_clipped):
                assert np.array_equal(x, np.clip(raw, SPACE.low, SPACE.high))
                outside = [n for n, v, lo, hi in zip(SPACE.names, raw, SPACE.low, SPACE.high) if not lo <= v <= hi]
                assert names == outside
                named += bool(names)
        opt.tell(batch, [beyond(x) for x in batch])
    if name in STEPS_PAST_THE_BOUNDS:
        assert named > 0


def test_ask_clips_and_names_whatever_a_method_proposes():
    """The protocol itself, on a method that only proposes out of bounds: clipped values, and the
    names of the parameters that were clipped, per candidate, in the space's order."""
    from tasktune.optim.base import Optimizer

    class Wild(Optimizer):
        def _ask(self, n):
            return [np.array([0.2, 0.0, -0.3]), np.array([0.01, 0.06, 0.0])][:n]

        def _tell(self, candidates, trials):
            pass

    opt = Wild(SPACE, START)
    (start,) = opt.ask(2)
    assert np.array_equal(start, START) and opt.last_clipped == [[]]
    first, second = opt.ask(2)
    assert first.tolist() == [0.05, 0.0, -0.05] and second.tolist() == [0.01, 0.05, 0.0]
    assert opt.last_clipped == [["p0", "p2"], ["p1"]]


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_trajectory(name):
    a = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    b = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    c = drive(make_optimizer(name, SPACE, START, seed=8), 20)
    assert np.array_equal(np.array(a), np.array(b))
    if not name.startswith("bobyqa"):  # a deterministic trust-region method: its seed only matters once it gives up
        assert not np.array_equal(np.array(a), np.array(c))


@pytest.mark.parametrize("name", NAMES)
def test_improves_on_the_start(name):
    opt = make_optimizer(name, SPACE, START, seed=2)
    drive(opt, 60)
    _, best = opt.best
    assert best.reward > reward(START).reward + 0.005


def test_a_benchmark_csv_from_before_the_per_action_column_is_read_and_extended(tmp_path):
    import csv

    from tasktune.bench.optimizers import COLUMNS, read_rows
    from tasktune.report.artefacts import read_benchmark

    old = [c for c in COLUMNS if c != "executions_to_action_success"]
    path = tmp_path / "runs.csv"
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, old)
        writer.writeheader()
        writer.writerow({c: "1" for c in old})
    before = path.read_text()
    assert read_benchmark(path)[0]["executions_to_action_success"] == ""  # the report reads it too ...
    assert path.read_text() == before  # ... and never writes
    rows = read_rows(path)
    assert rows[0]["executions_to_action_success"] == "" and rows[0]["optimizer"] == "1"
    assert path.read_text().splitlines()[0].split(",") == COLUMNS  # appending now matches the header
    with open(path, "w", newline="") as f:
        f.write("optimizer,something_else\nx,y\n")
    with pytest.raises(Exception, match="columns differ"):
        read_rows(path)


def test_bench_rl_updates_its_report_model_by_model(tmp_path):
    """A rerun of one model replaces its row in place; another model's row is appended; a file that
    is not such a report is refused in one line."""
    import json

    from tasktune.bench.rl_models import merge_report
    from tasktune.errors import TaskTuneError

    shipped = json.loads((Path(__file__).parents[1] / "benchmarks/results/rl.json").read_text())["models"]
    a, b = (dict(r) for r in shipped[:2])
    path = tmp_path / "rl.json"
    merge_report(path, [a, b])
    faster = {**a, "learning_steps": 1234}
    report = merge_report(path, [faster])
    assert [r["model"] for r in report["models"]] == [a["model"], b["model"]]
    assert report["models"][0]["learning_steps"] == 1234 and "1234" in (tmp_path / "rl.md").read_text()
    other = {**b, "model": "another"}
    assert [r["model"] for r in merge_report(path, [other])["models"]] == [a["model"], b["model"], "another"]
    path.write_text("[1, 2]")
    with pytest.raises(TaskTuneError, match="not a report"):
        merge_report(path, [a])


@pytest.mark.parametrize("name, design", [("bobyqa", 2 * SPACE.dim + 1), ("bobyqa-linear", SPACE.dim + 1)])
def test_bobyqa_steps_from_its_model_after_its_design_points(name, design):
    """Powell's 2n+1 design points (the start, one step each way per axis), or n+1 for bobyqa-linear; the
    next proposal is the model's own step, off the axes, and it is closer to the target than the start."""
    xs = np.array(drive(make_optimizer(name, SPACE, START, 0), design + 1))
    moves = xs - START
    on_one_axis = lambda m: np.count_nonzero(np.abs(m) > 1e-12) <= 1  # noqa: E731
    assert all(on_one_axis(m) for m in moves[:design])
    assert not on_one_axis(moves[design])
    assert np.linalg.norm(xs[design] - TARGET) < np.linalg.norm(START - TARGET)


def test_a_phase_with_patience_hands_over_once_it_stops_improving():
    """`random~2+bobyqa:stages` on peg-in-hole: random search proposes until two executions in a row did
    not raise its best reward, then BOBYQA goes on from that best; a fixed warm start (`random+...`)
    would have stopped at 3 whatever happened."""
    from tasktune.optim.plan import HANDOVER_EXECUTIONS, parse_entry, plan
    from tasktune.optim.session import optimize
    from tasktune.spec.loader import load_task
    from tasktune.spec.scenario import scenarios

    task = load_task("peg-in-hole")
    spec = plan(task, "peg-in-hole", parse_entry("random~2+bobyqa:stages"), scenarios(task, 1, 2024)[0], seed=3,
                budget=40)
    records = optimize(spec, task).records
    warm = [r.trial.reward for r in records if r.optimizer == "random"]
    assert records[len(warm)].optimizer == "bobyqa" and len(warm) <= HANDOVER_EXECUTIONS
    stalled = lambda k: k > 2 and max(warm[k - 2:k]) <= max(warm[:k - 2])  # noqa: E731
    assert stalled(len(warm)) or len(warm) == HANDOVER_EXECUTIONS
    assert not any(stalled(k) for k in range(1, len(warm)))  # it did not go on past a stall


@pytest.mark.parametrize("entry", ["random~0+bobyqa", "random~x+bobyqa", "random+bobyqa~2"])
def test_a_malformed_patience_is_refused(entry):
    from tasktune.errors import TaskTuneError
    from tasktune.optim.plan import parse_entry

    with pytest.raises(TaskTuneError, match="NAME~K"):
        parse_entry(entry)


def test_the_programmed_entry_executes_the_operators_parameters_once():
    """Table 3's no-tuning row: one execution of the programmed parameters (with the scenario's errors),
    then the run ends, succeeded or not."""
    from tasktune.optim.plan import parse_entry, plan
    from tasktune.optim.session import optimize
    from tasktune.spec.loader import load_task
    from tasktune.spec.scenario import scenarios

    task = load_task("peg-in-hole")
    case = scenarios(task, 1, 2024)[0]
    summary = optimize(plan(task, "peg-in-hole", parse_entry("programmed"), case, seed=0, budget=50), task)
    assert summary.executions == 1 and not summary.success
    assert summary.records[0].params == pytest.approx(case.programmed_parameters(task.space))


def test_bobyqa_s_place_stage_seats_the_peg_at_its_step_of_known_curvature(monkeypatch):
    """Table 3's third scenario (vision and programming errors), BOBYQA by stages: the pick holds the peg
    at once; the place stage starts from it, executes its design points along insert.x and insert.y, and
    the step to the top of the squared distance's paraboloid seats the peg: execution 4. Without that step,
    Powell's own 2n + 1 = 7 design points and a model step: execution 8; told eq. (6)'s cone, more."""
    from tasktune.optim.plan import parse_entry, plan
    from tasktune.optim.session import optimize
    from tasktune.spec.loader import load_task
    from tasktune.spec.scenario import scenarios

    task = load_task("peg-in-hole")
    case = scenarios(task, 3, 2024)[2]

    def executions_to_success() -> int:
        return optimize(plan(task, "peg-in-hole", parse_entry("bobyqa:stages"), case, seed=2, budget=40),
                        task).executions_to_success

    assert executions_to_success() == 4
    monkeypatch.setattr(BOBYQA, "_curvature_step", lambda self: None)
    assert executions_to_success() == 8
    monkeypatch.setattr(BOBYQA, "fits_quadratic", property(lambda self: False))
    assert executions_to_success() > 8


def test_bobyqa_asked_for_margins_ends_with_a_centred_pick_and_a_centred_peg():
    """Transfer's margins (bench transfer's VARIANTS) on Table 3's first scenario, whose shipped answer
    closes 7.3 mm off the peg's axis and seats it 1.4 mm off the hole's (both work in PyBullet, neither
    in franka-sim): asked for a pick within 2 mm and a seat within 1 mm, BOBYQA by
    stages ends where both hold, in PyBullet's ground truth (the fingers' closing point against the
    true peg's axis; the seated peg's base against the hole's)."""
    from tasktune.bench.transfer import CENTER_TOLERANCE, PICK_TOLERANCE, VARIANTS
    from tasktune.optim.plan import parse_entry, plan
    from tasktune.optim.session import optimize
    from tasktune.spec.loader import load_task
    from tasktune.spec.scenario import scenarios
    from tasktune.task.execution import Executor

    shipped = load_task("peg-in-hole")
    case = scenarios(shipped, 1, 2024)[0]
    for variant, task in (("", shipped), ("-centred", load_task("peg-in-hole", VARIANTS["-centred"]))):
        summary = optimize(plan(task, "peg-in-hole", parse_entry("bobyqa:stages"), case, seed=0, budget=40), task)
        assert summary.success
        with Executor(shipped) as executor:
            action = executor.execute(summary.best_params, case.localization(shipped)).actions[0]
        pick_offset = action.distances.d_hgo
        seat_offset = float(np.linalg.norm(action.state.object_base[:2] - action.state.seat[:2]))
        assert action.success
        if variant:
            assert pick_offset <= PICK_TOLERANCE and seat_offset <= CENTER_TOLERANCE
        else:
            assert pick_offset > PICK_TOLERANCE and seat_offset > CENTER_TOLERANCE  # what the margins change


@pytest.mark.parametrize("curvature, start", [(100.0, (0.0, 0.0)), (None, (0.0, 0.0)), (100.0, (-0.038, 0.039))])
def test_bobyqa_steps_to_a_known_paraboloid_s_top_after_one_design_point_per_horizontal_axis(curvature, start):
    """Told a squared horizontal distance of known curvature, the 4th candidate (start, +x, +y, step) is
    the paraboloid's top, computed here from the geometry, also from a start by the bounds (where Powell's
    design point along y is shortened to fit); the solver then asks for its own next design point (+z) as
    if the step had not been taken. Told rewards of unknown curvature, no step: the 4th candidate is
    Powell's +z design point."""
    space = ParameterSpace([Parameter(f"insert.{a}", 0.0, -0.04, 0.04, 0.01) for a in "xyz"])
    top = np.array([0.0123, -0.0071])
    optimizer = BOBYQA(space, [*start, 0.0], seed=0)
    optimizer.horizontal = np.array([True, True, False])
    asked = []
    try:
        for _ in range(5):
            x = optimizer.ask(1)[0]
            asked.append(x)
            reward = 0.9 - 100.0 * float(np.sum((x[:2] - top) ** 2))  # 1 - ... of a part 10 cm above its seat
            optimizer.tell([x], [Trial(reward, True, False, False, False, False, curvature=curvature)])
    finally:
        optimizer.close()
    assert asked[1][1:] == pytest.approx([start[1], 0]) and asked[1][0] > start[0]  # Powell's +x, then +y
    assert asked[2][0] == pytest.approx(start[0]) and asked[2][1] > start[1]
    z_point = pytest.approx([*start, 0.5 * 0.01])  # Powell's +z: rhobeg, 0.5 delta_max
    if curvature:
        assert asked[3] == pytest.approx([*top, 0.0], abs=1e-9)
        assert asked[4] == z_point
    else:
        assert asked[3] == z_point
