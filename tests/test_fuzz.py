"""R1, bad input, fuzzed: task files mutated field by field (types, ranges, missing and unknown
fields, cross references, YAML garbage) and every command's arguments. Whatever comes in, the
answer is a result, or one line naming what is wrong with exit code 2: never a traceback."""

import contextlib
import copy
import io
import json
import os
from importlib import resources
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tasktune.console import main
from tasktune.errors import TaskTuneError
from tasktune.spec.loader import load_task

BASE = yaml.safe_load(resources.files("tasktune.tasks").joinpath("peg-in-hole.yaml").read_text())
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                       HealthCheck.too_slow])


def paths(node, prefix=()):
    """Every location in a nested task file (mappings and lists)."""
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from paths(value, (*prefix, i))


LOCATIONS = [p for p in paths(BASE) if p]
REFERENCES = ["peg", "hole", "world", "tcp", "grasp.x", "insert.z", "nope", "", "peg.x"]
values = st.one_of(
    st.none(), st.booleans(), st.integers(-10**9, 10**9),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12), st.sampled_from(REFERENCES),
    st.lists(st.floats(-1, 1), max_size=4), st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)


def set_at(node, path, value):
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def delete_at(node, path):
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]


@st.composite
def mutated_task_files(draw):
    raw = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        live = [p for p in paths(raw) if p]
        path = draw(st.sampled_from(live))
        kind = draw(st.sampled_from(["replace", "delete", "unknown", "scale"]))
        parent = raw
        try:
            for key in path[:-1]:
                parent = parent[key]
            if kind == "replace":
                set_at(raw, path, draw(values))
            elif kind == "delete":
                delete_at(raw, path)
            elif kind == "unknown" and isinstance(parent, dict):
                parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
            elif kind == "scale" and isinstance(parent[path[-1]], (int, float)) and not isinstance(parent[path[-1]], bool):
                parent[path[-1]] = parent[path[-1]] * draw(st.sampled_from([-1, 0, 0.5, 2, 1e6]))
        except (KeyError, IndexError, TypeError):
            pass  # an earlier mutation removed the place; the file is still a test case
    return yaml.safe_dump(raw)


def assert_one_line(exc: TaskTuneError, source: str | None = None):
    message = str(exc)
    assert "\n" not in message and message.strip(), message
    if source is not None:
        assert message.startswith(source), message


@FUZZ
@given(text=mutated_task_files())
def test_a_mutated_task_file_loads_or_is_refused_in_one_line(text, tmp_path):
    path = tmp_path / "task.yaml"
    path.write_text(text)
    try:
        load_task(path)
    except TaskTuneError as exc:
        assert_one_line(exc, str(path))


@FUZZ
@given(text=st.one_of(st.text(max_size=200), st.binary(max_size=200).map(lambda b: b.decode("latin-1")),
                      st.sampled_from(["{", "[", "a: [1,", "- - -", "!!python/object:os.system ls", "a: b: c",
                                       "\t- x", "%YAML 9.9\n---\n", "name: x\n" * 3, "objects: 3"])))
def test_yaml_garbage_is_refused_in_one_line(text, tmp_path):
    path = tmp_path / "garbage.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    try:
        load_task(path)
    except TaskTuneError as exc:
        assert_one_line(exc, str(path))


@FUZZ
@given(overrides=st.lists(st.one_of(
    st.builds(lambda p, v: f"{'.'.join(map(str, p))}={v}", st.sampled_from(LOCATIONS),
              st.sampled_from(["1", "-1", "0", "1e9", "nan", "inf", "x", "[1, 2]", "{a: 1}", "", "null", "true"])),
    st.text(max_size=20)), max_size=3))
def test_set_overrides_are_applied_or_refused_in_one_line(overrides):
    try:
        load_task("peg-in-hole", overrides)
    except TaskTuneError as exc:
        assert_one_line(exc)


# ---------------------------------------------------------------------------- command arguments


def tasktune_in_process(argv, cwd: Path) -> tuple[int, str, str]:
    """Run the console entry point in this process (as a user would, but faster than a subprocess)."""
    out, err = io.StringIO(), io.StringIO()
    previous = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(argv), route_c_stdout=False)
            except SystemExit as exc:
                code = exc.code
    finally:
        os.chdir(previous)
    return code, out.getvalue(), err.getvalue()


def check_answer(code, stdout, stderr, argv):
    assert code in (0, 2), (argv, code, stderr[-2000:])
    assert "Traceback" not in stderr + stdout, (argv, stderr[-2000:])
    if code == 2:
        errors = [line for line in stderr.splitlines() if line.startswith("error")]
        assert len(errors) == 1, (argv, stderr)


NUMBERS = ["0", "1", "-3", "2.5", "abc", "", "1e99", "nan"]
PAIRS = ["0.004,0", "sample", "none", "abc", "1,2,3", "nan,0", ",", "0.01,-0.01"]
TASKS = ["peg-in-hole", "peg-grasp", "nope", "missing.yaml", "../etc"]
MODEL = str(Path(__file__).resolve().parents[1] / "models" / "position")

# Per command: options with good and bad values. `cheap` commands may run for real with the good
# ones (tiny budgets); the others always get at least one bad value, so they answer at once.
COMMANDS = {
    "run": (True, {"": TASKS[:3], "--set": ["grasp.x=0.004", "grasp.x=9", "objects.hole.radius=x", "a=b", "="],
                   "--vision-error": PAIRS, "--seed": NUMBERS, "--video": ["x.gif", "x.mp4", "/nonexistent/x.gif"],
                   "--stills": ["x.png", "x.jpg"], "--after": ["close", "nope"]}),
    "optimize": (True, {"": TASKS[:3], "--optimizer": ["random", "cma", "nope", "rl"], "--budget": ["1", "2", "0", "x"],
                        "--vision-error": PAIRS, "--programming-error": ["none", "sample", "grasp.x=0.01", "grasp.q=1",
                                                                         "grasp.x=abc", "x"],
                        "--mode": ["joint", "stages", "actions", "sideways"], "--until": ["success", "budget", "never"],
                        "--batch": ["1", "0", "x"], "--resume": ["missing-run"], "--model": [MODEL, "missing"],
                        "--warm-start": ["missing"], "--seed": NUMBERS}),
    "evaluate": (True, {"": [MODEL, "missing", "."], "--episodes": ["1", "2", "0", "x"], "--seed": NUMBERS,
                        "--sim": [None], "--json": [None]}),
    "plot": (True, {"": [MODEL + "-missing", ".", "missing"]}),
    "optimizers": (True, {}),
    "train": (False, {"": ["position", "generic-position", "nope"], "--steps": ["0", "x", "-1"],
                      "--set": ["learning_rat=1", "gamma=2", "net_arch=[]", "x"], "--seed": ["x", "1.5"]}),
    "calibrate": (False, {"--cases": ["10", "x", "-1"], "--from-cases": ["missing.json", "bad.json", "empty.json"],
                          "--seed": ["x"]}),
    "bench sim": (False, {"--runs": ["0", "1", "x"], "--offsets": ["1", "x"], "--seed": ["x"]}),
    "bench optimizers": (False, {"--optimizers": ["nope", "rl", "cma:sideways", ",", "rl+nope"], "--runs": ["0", "x"],
                                 "--budget": ["0", "x"], "--task": ["nope"], "--workers": ["0"]}),
    "bench rl": (False, {"": ["missing", "."], "--episodes": ["0", "x"], "--sim-episodes": ["-1", "x"]}),
}
BAD = {"0", "-1", "-3", "x", "abc", "", "nan", "1e99", "nope", "missing", "missing.json", "bad.json", "empty.json",
       "sideways", "never", ",", "rl", "rl+nope", "cma:sideways", "learning_rat=1", "gamma=2", "net_arch=[]", "1.5",
       "1", "10"}


@st.composite
def command_lines(draw, command):
    cheap, options = COMMANDS[command]
    argv = command.split()
    chosen = draw(st.lists(st.sampled_from(sorted(options)), unique=True, max_size=len(options))) if options else []
    values = {}
    for option in chosen:
        values[option] = draw(st.sampled_from(options[option]))
    if not cheap and not any(v in BAD for v in values.values()):
        option = draw(st.sampled_from(sorted(options)))
        values[option] = draw(st.sampled_from([v for v in options[option] if v in BAD]))
    for option, value in values.items():
        if option == "":
            argv.append(value)
        elif value is None:
            argv.append(option)
        else:
            argv += [option, value]
    if command == "optimize":
        argv += ["--budget", "2", "--out", "run-" + str(draw(st.integers(0, 10**9)))]  # stays cheap
    if command == "evaluate":
        argv += ["--episodes", "2"]
    return argv


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    directory = tmp_path_factory.mktemp("fuzz")
    (directory / "bad.json").write_text("{not json")
    (directory / "empty.json").write_text(json.dumps({"fit": [], "check": [{"params": {}}]}))
    return directory


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_arguments_fuzzed(command, workdir):
    @settings(max_examples=40 if COMMANDS[command][0] else 60, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(argv=command_lines(command))
    def check(argv):
        check_answer(*tasktune_in_process(argv, workdir), argv)

    check()


@pytest.mark.parametrize("argv, fragment", [
    (["run", "peg-in-hole", "--seed", "x"], "--seed"),
    (["run"], "Missing argument 'task'"),
    (["optimize", "--optimizer", "rl"], "needs --model"),
    (["optimize", "--mode", "sideways"], "--mode"),
    (["optimize", "--until", "never"], "--until"),
    (["optimize", "--batch", "0"], "--batch"),
    (["optimize", "--workers", "0"], "--workers"),
    (["evaluate", "missing"], "no such model directory"),
    (["evaluate", MODEL, "--episodes", "0"], "--episodes"),
    (["evaluate", MODEL, "--sim", "--vision-error", "x"], "unexpected extra argument"),
    (["plot", "missing"], "missing"),
    (["train", "position", "--steps", "0"], "--steps"),
    (["train", "position", "--set", "gamma=2"], "gamma"),
    (["calibrate", "--cases", "10"], "--cases"),
    (["calibrate", "--from-cases", "missing.json"], "no such file"),
    (["calibrate", "--from-cases", "bad.json"], "not JSON"),
    (["calibrate", "--from-cases", "empty.json"], "non-empty"),
    (["bench", "sim", "--runs", "1"], "--runs"),
    (["bench", "optimizers", "--optimizers", "nope"], "unknown optimizer 'nope'"),
    (["bench", "optimizers", "--optimizers", "rl"], "needs --model"),
    (["bench", "optimizers", "--optimizers", "cma:sideways"], "unknown mode 'sideways'"),
    (["bench", "optimizers", "--task", "nope"], "nope"),
    (["bench", "rl", "missing"], "no such model directory"),
    (["nope"], "No such command"),
])
def test_each_command_s_bad_options_exit_2_in_one_line(argv, fragment, workdir):
    code, out, err = tasktune_in_process(argv, workdir)
    check_answer(code, out, err, argv)
    assert code == 2, (argv, err)
    assert fragment in err, (argv, err)
