"""The multi-action assembly in PyBullet: physical outcomes per action and for the whole task."""

import json

import numpy as np
import pytest

from cli_helpers import json_output, tasktune_here
from tasktune.task.execution import Executor
from tasktune.spec.loader import action_stages, load_task
from tasktune.judge.truth import judge_action


@pytest.fixture(scope="module")
def assembly():
    with Executor(load_task("assembly")) as ex:
        yield ex


def seated_on(result, part, x, y, z, within=0.0015):
    position = np.array(result.object_poses[part]["position"])
    return bool(np.all(np.abs(position[:2] - [x, y]) <= within) and abs(position[2] - z) <= 0.003)


def test_the_built_in_assembly_has_its_parts_and_actions_in_order():
    task = load_task("assembly")
    assert set(task.spec.objects) == {"holder", "container", "hexagon", "lid"}
    assert [(a.object, a.target) for a in task.spec.actions] == [("container", "holder"), ("hexagon", "container"),
                                                                 ("lid", "container")]
    assert len(task.space) == 18


def test_the_nominal_assembly_succeeds_part_by_part(assembly):
    result = assembly.execute()
    assert result.failure is None and result.success
    assert [a.success for a in result.actions] == [True, True, True]
    holder = assembly.cell.objects["holder"].position
    assert seated_on(result, "container", *holder, 0.0)  # in the holder, on the table
    x, y, _ = result.object_poses["container"]["position"]
    assert seated_on(result, "hexagon", x, y, 0.005)  # on the container's floor
    assert seated_on(result, "lid", x, y, 0.034)  # over the container, resting on the hexagon


@pytest.mark.parametrize("action, parameter", [(0, "container.insert.x"), (1, "hexagon.insert.y"), (2, "lid.insert.x")])
def test_a_part_3_mm_off_its_axis_fails_that_action(assembly, action, parameter):
    result = assembly.execute({parameter: 0.003})
    assert [a.success for a in result.actions[:action]] == [True] * action
    assert not result.actions[action].success and not result.success
    assert "jammed" in result.failure


def test_a_container_knocked_over_after_its_action_fails_the_task(assembly):
    """The task is judged on the physical end state: a container pushed over fails action 1 (and so
    the task), though each action succeeded when it ended."""
    result = assembly.execute()
    assert result.success
    cell = assembly.cell
    container = cell.objects["container"].body
    cell.bullet.resetBasePositionAndOrientation(container, [0.45, 0.0, 0.03],
                                                cell.bullet.getQuaternionFromEuler([1.57, 0, 0]))
    for _ in range(240):
        cell.world.step()
    actions = assembly.task.spec.actions
    outcomes = [judge_action(cell, a, None, "eq6") for a in actions]
    assert cell.tilt_deg("container") > 45
    assert not outcomes[0].inserted and not outcomes[0].centered


def test_a_hexagon_turned_30_degrees_does_not_go_in():
    """Grasped turned by 30 degrees (across its corners), the hexagon meets the cavity corner to flat."""
    turned = load_task("assembly", ["actions.1.skills.0.rotation=[0, 0, 0.5236]"])
    with Executor(turned) as ex:
        result = ex.execute()
    assert result.actions[0].success and result.actions[1].grasped
    assert not result.actions[1].inserted and not result.success
    assert result.object_poses["hexagon"]["position"][2] > 0.03  # held above the container's rim


def test_run_reports_every_action_and_the_per_part_errors():
    out = json_output(tasktune_here("run", "assembly", "--vision-error", "hexagon=0.004,0", "--json"))
    assert [a["name"] for a in out["actions"]] == ["insert_container", "place_hexagon", "close_lid"]
    assert out["vision_errors"]["hexagon"] == [0.004, 0.0]
    assert all(v == [0.0, 0.0] for k, v in out["vision_errors"].items() if k != "hexagon")
    assert out["actions"][0]["inserted"] and not out["actions"][1]["inserted"] and not out["success"]


def test_the_actions_mode_tunes_an_action_only_after_the_earlier_one_succeeds(tmp_path):
    run = tmp_path / "run"
    out = json_output(tasktune_here("optimize", "assembly", "--mode", "actions", "--optimizer", "bobyqa", "--seed", "2",
                                    "--budget", "40", "--until", "success", "--vision-error", "none",
                                    "--programming-error", "container.insert.x=0.004,hexagon.insert.y=-0.003",
                                    # the task's radius for its 2-parameter stages (1.0) overshoots a 4 mm
                                    # error in six parameters at once: BOBYQA's default here
                                    "--set", "optimizers.bobyqa.rhobeg=0.5", "--out", str(run), "--json"))
    records = [json.loads(line) for line in (run / "runlog.jsonl").read_text().splitlines()[1:]]
    assert out["executions"] == len(records) < 40  # it stops at the whole task's first success, the lid's
    assert records[-1]["action"] == "close_lid" and records[-1]["task"]["success"]
    assert not any(r["task"]["success"] for r in records[:-1])
    order = [r["action"] for r in records]
    assert order[0] == "insert_container"
    first_success = next(r["i"] for r in records if r["action"] == "insert_container" and r["trial"]["success"])
    assert all(r["i"] > first_success for r in records if r["action"] == "place_hexagon")
    assert order == sorted(order, key=["insert_container", "place_hexagon", "close_lid"].index)
    tuned = [r for r in records if r["action"] == "place_hexagon"]
    assert tuned and len({r["params"]["container.insert.x"] for r in tuned}) == 1  # action 1 kept at its best
    # the benchmark's per-action column: when each action first succeeded, counted from the start
    from tasktune.bench.optimizers import executions_to_action_success
    from tasktune.optim.run import Record

    per_action = executions_to_action_success([Record.from_entry(r) for r in records], load_task("assembly"))
    assert list(per_action) == ["insert_container", "place_hexagon", "close_lid"]
    assert per_action["insert_container"] == first_success
    hexagon = next((r["i"] for r in tuned if r["trial"]["success"]), None)
    assert per_action["place_hexagon"] == hexagon and (hexagon is None or hexagon > first_success)


def test_a_variant_with_other_sizes_is_only_a_task_file(tmp_path):
    from importlib import resources

    text = resources.files("tasktune.tasks").joinpath("assembly.yaml").read_text()
    smaller = (text.replace("width: 0.05\n", "width: 0.044\n").replace("radius: 0.026 ", "radius: 0.023 ")
               .replace("cavity_width: 0.032", "cavity_width: 0.028").replace("width: 0.03\n", "width: 0.026\n")
               .replace("width: 0.062", "width: 0.056").replace("cavity_width: 0.052", "cavity_width: 0.046"))
    path = tmp_path / "small-assembly.yaml"
    path.write_text(smaller.replace("name: assembly", "name: small-assembly"))
    task = load_task(path)
    assert task.spec.objects["container"].width == 0.044 and task.spec.objects["hexagon"].width == 0.026
    with Executor(task) as ex:
        result = ex.execute()
    assert result.success, result.failure


def test_an_execution_does_not_depend_on_the_executions_before_it():
    """Measured here: with several movable parts, PyBullet's body order and the IK's state per robot
    made every other execution differ (by 0.2 N in the lid's insertion). Both are reset now."""
    values = {"lid.insert.x": 0.004, "container.grasp.x": -0.0018, "container.grasp.y": 0.0045,
              "hexagon.insert.x": -0.0018, "hexagon.insert.y": 0.0045}
    errors = {"container": (0.0018, -0.0045)}
    with Executor(load_task("assembly")) as first, Executor(load_task("assembly")) as second:
        runs = [first.execute(values, errors, until_action=2) for _ in range(3)]
        runs.append(second.execute(values, errors, until_action=2))
    histories = [np.concatenate([h.reshape(-1) for h, _ in r.phases.values()]) for r in runs]
    for other in histories[1:]:
        assert np.array_equal(histories[0], other)


class _ScriptedCell:
    """A cell whose outcomes a test scripts: `outcome(until)` gives (task trial, action trial) for an
    execution that stops after action `until`."""

    workers = 1

    def evaluate(self, jobs):
        from tasktune.optim.evaluators import Evaluation

        out = []
        for params, _, _, until in jobs:
            task, action = self.outcome(until)
            out.append(Evaluation(params, task, (action,) * len(self.task.spec.actions)))
        return out

    def close(self):
        pass


class _KnockingLid(_ScriptedCell):
    """Every action succeeds, but the first closings of the lid knock the container out of the holder,
    so the task fails (the lid action alone looks fine)."""

    def __init__(self, task, knocks: int):
        self.task, self.knocks, self.closings = task, knocks, 0

    def outcome(self, until):
        from tasktune.optim.base import Trial

        last = until == len(self.task.spec.actions) - 1
        task_ok = last and self.closings >= self.knocks
        self.closings += last
        knocked = last and not task_ok  # executions that stop earlier end without a failure
        task = Trial(1.0, True, False, True, True, task_ok, "container knocked out" if knocked else None)
        return task, Trial(1.0, True, False, True, True, True)


def test_the_last_action_is_tuned_until_the_whole_task_succeeds():
    from tasktune.optim.run import Optimization, Phase, RunSpec
    from tasktune.spec.scenario import Scenario

    task = load_task("assembly")
    spec = RunSpec(task="assembly", phases=[Phase("random", "stages")], seed=0, budget=40,
                   scenario=Scenario((0.0, 0.0), {}).as_dict())
    summary = Optimization(spec, _KnockingLid(task, knocks=3), task=task).run()
    assert summary.success  # before the fix: the first lid closing ended the run, the task failed
    # one execution per stage of the first two actions; then the lid's pick (the scripted cell's first
    # knock) and its closings: two more knocks, then one that holds
    earlier = sum(len(action_stages(task.spec, k)) for k in range(len(task.spec.actions) - 1))
    assert summary.executions == earlier + 1 + 3


def test_the_fit_angular_play_keeps_half_the_clearance():
    """How far a part may be turned in its cavity keeping half its clearance, from the geometry of the task
    file's sizes, written out here. A square of width w turned by t spans w (cos t + sin t) across a flat
    of its square cavity c; half the clearance kept is a span of (w + c) / 2. A hexagon w across flats (its
    corners at R = w / sqrt 3) turned by t spans 2 R cos(30 deg - t) across a flat of its hexagonal cavity."""
    from tasktune.spec.schema import angular_play_deg

    task = load_task("assembly")
    parts = task.spec.objects

    def square(w, c):
        return np.degrees(np.arcsin((w + c) / 2 / (w * np.sqrt(2)))) - 45.0

    def hexagon(w, c):
        return 30.0 - np.degrees(np.arccos((w + c) / 2 / (2 * w / np.sqrt(3))))

    holder, container, hexagon_part, lid = (parts[n] for n in ("holder", "container", "hexagon", "lid"))
    expected = [square(container.width, 2 * holder.radius),  # the holder's cavity: its radius is half its width
                hexagon(hexagon_part.width, container.cavity_width),
                square(container.width, lid.cavity_width)]
    plays = [angular_play_deg(parts[a.object], parts[a.target], a.fit) for a in task.spec.actions]
    assert plays == pytest.approx(expected, abs=1e-6)
    assert 1.1 < expected[0] < 1.2 and 3.4 < expected[1] < 3.6  # the README's 1.2 and 3.5 degrees
    peg = load_task("peg-in-hole").spec
    assert angular_play_deg(peg.objects["peg"], peg.objects["hole"], "into") is None  # round: turning is free


def test_a_container_grasped_off_centre_is_held_turned_and_the_pick_stage_goes_on(assembly):
    """Across the pads a grasp 4 mm off turns the container in the hand by about 2.5 degrees: held, but
    past the fit's play, so the pick stage's goal ("aligned") is not reached and no place offset seats it."""
    off = assembly.execute({"container.grasp.y": 0.004}, {}, until_action=0).actions[0]
    assert off.grasped and not off.aligned and not off.success
    nominal = assembly.execute({}, {}, until_action=0).actions[0]
    assert nominal.grasped and nominal.aligned and nominal.success
    assert [s.goal for s in action_stages(load_task("assembly").spec, 0)] == ["aligned", "success"]


def test_a_round_part_is_aligned_whenever_it_is_grasped(executor):
    """For the peg the pick goal stays the paper's: grasped (and an older run log without the flag reads so)."""
    from tasktune.optim.base import Trial

    for params in ({}, {"grasp.x": 0.012}, {"grasp.x": 0.04}):
        outcome = executor.execute(params).actions[0]
        assert outcome.aligned == outcome.grasped
    old = Trial(reward=0.9, grasped=True, collided=False, centered=False, inserted=False, success=False)
    logged_before = {k: v for k, v in old.as_dict().items() if k != "aligned"}
    assert old.aligned and Trial.from_dict(logged_before).aligned
    assert not Trial.from_dict({**logged_before, "grasped": False}).aligned


class _SlidIn(_ScriptedCell):
    """The container's first insertions give up ("jammed") yet leave it seated, as one that slid in on
    release does; the task stops there. Then one runs clean; every other action succeeds."""

    def __init__(self, task, slid: int):
        self.task, self.slid, self.insertions = task, slid, 0

    def outcome(self, until):
        from tasktune.optim.base import Trial

        failure = None
        if until == 0:
            self.insertions += 1
            if 1 < self.insertions <= 1 + self.slid:  # the first execution is the pick stage's
                failure = "container_insert: jammed: stopped 2.5 cm above holder"
        task = Trial(1.0, True, False, True, True, until == 2 and failure is None, failure)
        return task, Trial(1.0, True, False, True, True, True, failure)


def test_an_earlier_part_seated_after_its_skill_gave_up_is_tuned_on():
    """A seated container whose insertion skill failed ends the task there: the hexagon is never placed,
    so the container's place stage goes on until an insertion that runs clean (it moved on at once)."""
    from tasktune.optim.run import Optimization, Phase, RunSpec
    from tasktune.spec.scenario import Scenario

    task = load_task("assembly")
    spec = RunSpec(task="assembly", phases=[Phase("random", "stages")], seed=0, budget=40,
                   scenario=Scenario((0.0, 0.0), {}).as_dict())
    summary = Optimization(spec, _SlidIn(task, slid=3), task=task).run()
    container = [r.trial.failure for r in summary.records if r.action == "insert_container"]
    assert summary.success
    assert len(container) == 1 + 3 + 1 and container[-1] is None  # its pick, 3 that gave up, 1 clean


@pytest.mark.parametrize("grasp, vision, held", [
    ((0.0, 0.0), (0.0, 0.0), True),  # the nominal pick
    ((-0.002, 0.0), (0.002, 0.0), True),  # a 2 mm localization error, corrected by the grasp: centred
    ((0.003, 0.0), (0.0, 0.0), True),  # 3 mm along the pads: held off-centre, not turned
    ((0.001, -0.002), (0.002, 0.0015), True),  # 3 mm along, 0.5 mm across, partly from the vision error
    ((0.0, 0.0015), (0.0, 0.0), True),  # 1.5 mm across the pads: turned as they meet it
    ((0.0, 0.006), (0.0, 0.0), True),  # 6 mm across the pads: held, turned past the fit's play
    ((0.04, 0.0), (0.0, 0.0), False),  # pads 4 cm along: beside the 5 cm container, the stage still told how far
], ids=["nominal", "corrected", "along", "partly-vision", "across", "far-across", "beside"])
def test_a_flat_sided_part_counts_as_aligned_only_when_picked_centred_across_the_pads(assembly, grasp, vision,
                                                                                       held):
    """Pads closing off-centre across a flat part push it round as they meet it; along the pads they hold
    it off-centre without turning it (diagnostics/grasp_turn.py). So the pick stage's goal for such a part
    is a pick within the fit's clearance (1 mm) of its true axis across the pads (world y: the tool points
    down, its fingers closing along y), and the stage is told how far from that axis the pads closed,
    squared, held or not: d the horizontal distance from the commanded grasp (detected container = true +
    localization error, plus the grasp offsets) to the true container, computed here, the reward
    1 - d^2 / 0.3 (eq. (6)'s saturation of d_hgo, 0.3 m: a range of [0.7, 1])."""
    values = {"container.grasp.x": grasp[0], "container.grasp.y": grasp[1]}
    pick = assembly.execute(values, {"container": vision}, until_action=0).actions[0]
    d = float(np.hypot(grasp[0] + vision[0], grasp[1] + vision[1]))
    across = abs(grasp[1] + vision[1])
    assert pick.grasped == held and pick.aligned == (held and across <= 0.001)
    if held and across < 0.001:  # held square: the turn it was given is within the fit's play (1.2 degrees)
        assert abs(np.degrees(pick.state.grasp_yaw)) < 1.2
    assert pick.grasp_reward == pytest.approx(1 - d ** 2 / 0.3, abs=1e-9)


def test_a_pick_stage_is_told_the_grasp_and_a_place_stage_eq6():
    from tasktune.optim.base import Trial

    trial = Trial(reward=0.97, grasped=True, collided=False, centered=False, inserted=False, success=False,
                  grasp_reward=0.9999)
    assert trial.as_seen_by("aligned").reward == trial.as_seen_by("grasped").reward == 0.9999
    assert trial.as_seen_by("success").reward == 0.97
    logged = Trial.from_dict(trial.as_dict())
    assert logged.grasp_reward == 0.9999  # a resumed run tells its optimizer the same
    peg = Trial(reward=0.5, grasped=True, collided=False, centered=False, inserted=False, success=False)
    assert peg.as_seen_by("aligned").reward == 0.5  # a round part's pick: eq. (6), as the paper's


def test_a_round_part_has_no_grasp_reward(executor):
    """The peg's pick stage is judged on eq. (6) as before: its trajectories do not change."""
    assert executor.execute({"grasp.x": 0.004}).actions[0].grasp_reward is None


def test_the_lid_held_high_closes_and_is_judged_on_the_part():
    """The insertion's depth check reads the part's base (the TCP less the grasp height): the lid held
    8 mm higher than programmed closes the container; a check on the TCP would call it jammed, 8 mm
    above where a nominal lid's TCP stops."""
    task = load_task("assembly")
    with Executor(task) as ex:
        nominal = ex.execute({}, {})
        high = ex.execute({"lid.grasp.z": 0.035}, {})
    assert nominal.success and high.success and high.failure is None
    lid_height = lambda r: r.object_poses["lid"]["position"][2]  # noqa: E731
    assert lid_height(high) == pytest.approx(lid_height(nominal), abs=0.002)


@pytest.mark.parametrize("part", ["container", "hexagon", "lid"])
def test_the_lowest_approach_with_the_highest_grasp_does_not_press_the_part_into_its_target(part):
    """The z bounds keep the held part's base above its target's rim on the way: the transport cannot
    collide, and the nominal place still seats the part."""
    task = load_task("assembly")
    space = task.space
    params = {f"{part}.grasp.z": space[f"{part}.grasp.z"].high, f"{part}.insert.z": space[f"{part}.insert.z"].low}
    index = [a.object for a in task.spec.actions].index(part)
    with Executor(task) as ex:
        result = ex.execute(params, {}, until_action=index)
    outcome = result.actions[index]
    assert not outcome.collided and outcome.success, result.failure


def test_the_pick_stage_locates_a_flat_sided_part_in_few_picks():
    """BOBYQA's quadratic model fits the squared grasp distance: from a 15 mm programming error and a
    vision error, the container's pick stage reaches a centred hold within 10 executions."""
    from tasktune.spec.scenario import scenarios
    from tasktune.optim.evaluators import SerialEvaluator
    from tasktune.optim.run import Optimization, Phase, RunSpec

    task = load_task("assembly")
    case = scenarios(task, 1, 2024)[0].as_dict()
    spec = RunSpec(task="assembly", phases=[Phase("bobyqa", "stages")], seed=0, budget=12, scenario=case)
    evaluator = SerialEvaluator(task)
    try:
        records = Optimization(spec, evaluator, task=task).run().records
    finally:
        evaluator.close()
    first_aligned = next(r.index for r in records if r.trial.aligned)
    assert first_aligned <= 10
    assert not records[0].trial.aligned  # the programmed pick was off


def test_a_pick_the_arm_settles_short_of_is_aimed_again_and_held(assembly):
    """PyBullet's IK leaves the TCP 2 mm short at the container's corner of the workspace: with `reaim`
    the pick 1 mm to -x of the nominal one is reached and held; without, it was 'unreachable'."""
    result = assembly.execute({"container.grasp.x": -0.001}, {}, until_action=0)
    assert result.actions[0].grasped, result.failure
    assert "unreachable" not in (result.failure or "")
    task = load_task("assembly", ["actions.0.skills.0.reaim=false"])
    with Executor(task) as ex:
        stiff = ex.execute({"container.grasp.x": -0.001}, {}, until_action=0)
    assert "unreachable" in stiff.failure and not stiff.actions[0].grasped


@pytest.mark.parametrize("radius", [0.5, 2.0])
def test_the_radius_ablation_s_task_files_change_bobyqa_s_first_radius_and_nothing_else(radius):
    """examples/bobyqa-radius/ is an ablation only if the task executes as the shipped assembly: the same
    execution hash (what one execution does), another content hash (how it is optimized)."""
    from pathlib import Path

    shipped = load_task("assembly")
    examples = Path(__file__).parents[1] / "examples" / "bobyqa-radius"
    ablation = load_task(str(examples / f"assembly-rhobeg-{radius}.yaml"))
    assert ablation.execution_hash == shipped.execution_hash
    assert ablation.content_hash != shipped.content_hash
    assert ablation.spec.optimizers == {"bobyqa": {"rhobeg": radius}}
    assert shipped.spec.optimizers == {"bobyqa": {"rhobeg": 1.0}}
