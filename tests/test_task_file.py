import pytest

from tasktune.errors import TaskFileError
from tasktune.spec.loader import builtin_tasks, load_task


def test_builtin_peg_in_hole_has_the_papers_geometry():
    task = load_task("peg-in-hole")
    objects = task.spec.objects
    assert (objects["peg"].radius, objects["peg"].height) == (0.03, 0.10)
    assert (objects["hole"].radius, objects["hole"].depth) == (0.032, 0.07)
    assert task.space.names == ("grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z")
    assert "peg-grasp" in builtin_tasks()


def test_set_overrides_a_parameter_and_a_field():
    task = load_task("peg-in-hole", ["grasp.x=0.004", "objects.hole.radius=0.031", "physics.solver_iterations=80"])
    assert task.space["grasp.x"].default == 0.004
    assert task.spec.objects["hole"].radius == 0.031
    assert task.spec.physics.solver_iterations == 80
    centred = load_task("peg-in-hole", ["actions.0.success.pick_tolerance=0.002"])  # a field left at its default
    assert centred.spec.actions[0].success.pick_tolerance == 0.002
    assert centred.spec.actions[0].success.seat_tolerance == task.spec.actions[0].success.seat_tolerance


@pytest.mark.parametrize(
    "task, overrides, message",
    [
        ("peg-in-hole", ["grasp.x=0.5"], r"--set: grasp.x: 0.5 is outside its bounds \[-0.04, 0.04\]"),
        ("peg-in-hole", ["objects.hole.colour=1"], r"peg-in-hole.yaml: objects.hole.colour: unknown field"),
        ("peg-in-hole", ["objects.lid.radius=1"], r"--set: objects.lid.radius: unknown field"),
        ("peg-in-hole", ["objects.hole.radius=0.029"], r"objects.hole.radius: 0.029 leaves no clearance for 'peg'"),
        ("peg-in-hole", ["objects.peg.radius=-1"], r"objects.peg.radius: Input should be greater than 0"),
        ("peg-in-hole", ["grasp.x"], r"--set: grasp.x: expected FIELD=VALUE"),
        ("assembly", ["actions.0.skills.3.depth_check.of=wrist"],
         r"assembly.yaml: actions.0.skills.3.*depth_check.of: Input should be 'tcp' or 'part'"),
        ("assembly", ["actions.0.skills.0.reaim=3"],
         r"assembly.yaml: actions.0.skills.0.*reaim: Input should be a valid boolean"),
    ],
)
def test_bad_overrides_name_what_is_wrong(task, overrides, message):
    with pytest.raises(TaskFileError, match=message):
        load_task(task, overrides)


@pytest.mark.parametrize("overrides, message", [
    (["optimizers.bobyqa.radius=1"], r"assembly.yaml: optimizers.bobyqa.radius: not an option of bobyqa"),
    (["optimizers.newton={}"], r"assembly.yaml: optimizers.newton: unknown optimizer \(known: hill-climb"),
])
def test_a_task_file_s_optimizer_options_are_checked_when_a_run_is_planned(overrides, message):
    """The optimizers section names optimizers and their constructors' options: the run planner (the layer
    that knows the optimizers) refuses a typo before anything runs, naming the file and the field."""
    from tasktune.optim.plan import parse_entry, plan
    from tasktune.spec.scenario import Scenario

    task = load_task("assembly", overrides)
    with pytest.raises(TaskFileError, match=message):
        plan(task, "assembly", parse_entry("bobyqa:stages"), Scenario(), seed=0)


def test_malformed_and_missing_files(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nobjects: [unclosed\n")
    with pytest.raises(TaskFileError, match=r"bad.yaml: line \d+: malformed YAML"):
        load_task(bad)
    with pytest.raises(TaskFileError, match="no such task file or built-in task"):
        load_task(tmp_path / "missing.yaml")


def test_a_variant_is_only_a_file(tmp_path, peg_task):
    text = (
        "name: wide-peg\n"
        "objects:\n"
        "  peg: {shape: cylinder, radius: 0.025, height: 0.09, position: [0.5, -0.15]}\n"
        "  hole: {shape: hole, radius: 0.028, depth: 0.05, position: [0.45, 0.15]}\n"
        "parameters:\n"
        "  g: {default: 0.075, low: 0.05, high: 0.1, delta_max: 0.01}\n"
        "actions:\n"
        "  - name: pick_insert\n"
        "    object: peg\n"
        "    target: hole\n"
        "    skills:\n"
        "      - {skill: move_to, frame: peg, offset: [0, 0, g], approach: 0.05}\n"
        "      - {skill: gripper, command: close}\n"
        "      - {skill: move_to, frame: hole, offset: [0, 0, 0.1]}\n"
        "      - {skill: tactile, force_limit: 10}\n"
        "      - {skill: gripper, command: open}\n"
    )
    path = tmp_path / "wide.yaml"
    path.write_text(text)
    task = load_task(path)
    assert task.space.names == ("g",)
    assert task.spec.actions[0].skills[1].skill == "gripper"


def test_skill_references_are_checked(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text(
        "name: t\nobjects:\n  peg: {shape: cylinder, radius: 0.03, height: 0.1, position: [0.5, 0]}\n"
        "actions:\n  - name: a\n    skills:\n      - {skill: move_to, frame: peg, offset: [0, 0, zz]}\n"
    )
    with pytest.raises(TaskFileError, match=r"actions.0.skills.0.offset: unknown parameter 'zz'"):
        load_task(path)


def test_a_task_files_optimizer_options_reach_its_runs_but_not_its_recordings():
    """`optimizers:` sets how the task's processes start (resolved into the run spec, so the log says
    what ran; a run's own option wins); it changes the content hash of runs, not the execution hash
    that recordings and their models carry."""
    from tasktune.optim.run import Optimization, Phase, RunSpec
    from tasktune.optim.evaluators import SerialEvaluator

    task = load_task("assembly")
    assert task.spec.optimizers == {"bobyqa": {"rhobeg": 1.0}}
    evaluator = SerialEvaluator(task)
    try:
        spec = RunSpec(task="assembly", phases=[Phase("bobyqa"), Phase("cma")], budget=1)
        Optimization(spec, evaluator, task=task)
        own = RunSpec(task="assembly", phases=[Phase("bobyqa", options={"rhobeg": 0.3})], budget=1)
        Optimization(own, evaluator, task=task)
    finally:
        evaluator.close()
    assert spec.phases[0].options == {"rhobeg": 1.0} and spec.phases[1].options == {}
    assert own.phases[0].options == {"rhobeg": 0.3}
    retuned = load_task("assembly", ["optimizers.bobyqa.rhobeg=0.7"])
    assert retuned.execution_hash == task.execution_hash and retuned.content_hash != task.content_hash


@pytest.mark.parametrize("value", ["1e-3", "5e-05", "-2E-3"])
def test_a_parameter_set_in_exponent_notation_is_a_number(value):
    """`--set grasp.x=1e-3` is a number as `--set objects.hole.radius=32e-3` is (found by the fuzzer: YAML
    1.1 reads '1e-3' as a string, and the parameter was refused with "expected a number, got '1e-3'")."""
    assert load_task("peg-in-hole", [f"grasp.x={value}"]).space["grasp.x"].default == pytest.approx(float(value))
    assert load_task("peg-in-hole", ["objects.hole.radius=32e-3"]).spec.objects["hole"].radius == pytest.approx(0.032)


def test_the_horizontal_offsets_are_the_x_and_y_of_the_moves_to_the_part_and_its_target():
    """What a step of known curvature moves: the pick's and the place's x and y, never a height or the
    retreat's tcp-relative offset; in the assembly, each action's own part's."""
    from tasktune.spec.loader import horizontal_offsets

    assert horizontal_offsets(load_task("peg-in-hole").spec, 0) == {"grasp.x", "grasp.y", "insert.x", "insert.y"}
    assembly = load_task("assembly").spec
    assert horizontal_offsets(assembly, 1) == {"hexagon.grasp.x", "hexagon.grasp.y", "hexagon.insert.x",
                                                "hexagon.insert.y"}
