"""R1, bad input, fuzzed: task files mutated field by field (types, ranges, missing and unknown
fields, cross references, YAML garbage), `--set` overrides, and the arguments of every command.
Whatever comes in, the answer is a result, or one line naming what is wrong with exit code 2: never
a traceback. Where the input is known to be invalid (a word where the schema wants a number, an
unknown field, a required field deleted, a value no option accepts), it must be refused, and the
one error line must name what is wrong; where every value is valid, a cheap command must succeed."""

import copy
import itertools
import json
import os
import traceback
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cli_helpers import tasktune_in_process
from tasktune.errors import TaskFileError, TaskTuneError
from tasktune.spec.loader import load_task

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load(resources.files("tasktune.tasks").joinpath("peg-in-hole.yaml").read_text())
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                       HealthCheck.too_slow])
FUZZ_KNOWN = settings(FUZZ, max_examples=60)  # inputs of a known kind: fewer examples cover them


def paths(node, prefix=()):
    """Every location in a nested task file (mappings and lists)."""
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from paths(value, (*prefix, i))


def get_at(node, path):
    for key in path:
        node = node[key]
    return node


def set_at(node, path, value):
    get_at(node, path[:-1])[path[-1]] = value


def delete_at(node, path):
    del get_at(node, path[:-1])[path[-1]]


def dotted(path) -> str:
    return ".".join(map(str, path))


LOCATIONS = [p for p in paths(BASE) if p]
REFERENCES = ["peg", "hole", "world", "tcp", "grasp.x", "insert.z", "nope", "", "peg.x"]
values = st.one_of(
    st.none(), st.booleans(), st.integers(-10**9, 10**9),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12), st.sampled_from(REFERENCES),
    st.lists(st.floats(-1, 1), max_size=4), st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)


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


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("error")]


# ------------------------------------------------------------------------ task files, any mutation


@FUZZ
@given(text=mutated_task_files())
def test_a_mutated_task_file_loads_or_is_refused_in_one_line(text, tmp_path):
    """Any mutation (valid or not: a doubled radius is still a task): it loads, or it is refused in one
    line that starts with the file's name. The mutations known to be invalid are the next test's."""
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
    """Up to 200 characters of anything: never a task (one needs objects, parameters and actions with
    skills, more than that), so always refused, in one line starting with the file's name."""
    path = tmp_path / "garbage.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    with pytest.raises(TaskTuneError) as refused:
        load_task(path)
    assert_one_line(refused.value, str(path))


# ------------------------------------------------------------------- task files, known to be invalid

# The free mappings of a task file (their keys are names the file chooses); every other mapping is a
# schema model, where an unknown key is an error.
FREE = {("objects",), ("parameters",), ("forces", "recordings"), ("forces", "phases"),
        ("scenario", "programming_error")}
# Numbers the schema wants as numbers (a skill's offset may also name a parameter, so it is left out)
NUMBERS = [p for p in LOCATIONS if isinstance(get_at(BASE, p), (int, float)) and not isinstance(get_at(BASE, p), bool)
           and "offset" not in p]
MODELS = [p for p in paths(BASE) if isinstance(get_at(BASE, p), dict) and p not in FREE]
ANY = "*"
# Required fields: (the location, with * for any key or index; True when the error names the mapping
# that lost it: a union's tag, such as an object's shape or a skill's kind, decides what it is)
REQUIRED = [(("name",), False), (("objects",), False), (("actions",), False),
            (("objects", ANY, "shape"), True), (("objects", ANY, "radius"), False),
            (("objects", ANY, "position"), False),
            (("objects", "peg", "height"), False), (("objects", "hole", "depth"), False),
            *[(("parameters", ANY, key), False) for key in ("default", "low", "high", "delta_max")],
            (("actions", 0, "name"), False), (("actions", 0, "skills"), False),
            (("actions", 0, "skills", ANY, "skill"), True), (("actions", 0, "skills", 0, "frame"), False),
            (("actions", 0, "skills", 2, "frame"), False), (("actions", 0, "skills", 5, "frame"), False),
            (("actions", 0, "skills", 1, "command"), False), (("actions", 0, "skills", 4, "command"), False),
            (("actions", 0, "skills", 3, "depth_check", "frame"), False),
            (("actions", 0, "skills", 3, "depth_check", "max_height"), False),
            *[(("forces", "recordings", ANY, key), False) for key in ("axes", "phases", "points")],
            (("forces", "recordings", ANY, "axes", ANY, "parameter"), False)]


def matches(pattern, path) -> bool:
    return len(pattern) == len(path) and all(a == ANY or a == b for a, b in zip(pattern, path))


DELETABLE = [(p, dotted(p[:-1] if parent else p)) for p in LOCATIONS for pattern, parent in REQUIRED
             if matches(pattern, p)]
# A word, in no reading a number (pydantic reads "1e3", "inf" or "nan" as floats)
WORDS = st.text(st.sampled_from("abcdefghjkmopqrstuvwxyzABCDEFG_"), min_size=1, max_size=8).filter(
    lambda w: w.lower() not in ("inf", "infinity", "nan", "true", "false", "yes", "no", "on", "off", "null", "y", "n"))


@st.composite
def invalid_task_files(draw):
    """The base task with 1 to 3 mutations each known to be invalid, at places that do not contain one
    another; returns the file's text and, per mutation, the field an error about it names."""
    raw, named, touched = copy.deepcopy(BASE), [], []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["word", "unknown", "delete"]))
        if kind == "word":
            path = draw(st.sampled_from(NUMBERS))
            expected = dotted(path)
        elif kind == "unknown":
            parent = draw(st.sampled_from(MODELS + sorted(FREE)))
            key = "zz_" + draw(WORDS)
            path = (*parent, key)
            expected = dotted(path)
        else:
            path, expected = draw(st.sampled_from(DELETABLE))
        if any(path[:len(t)] == t or t[:len(path)] == path for t in touched):
            continue  # inside (or around) a place already mutated
        touched.append(path)
        if kind == "word":
            set_at(raw, path, draw(WORDS))
        elif kind == "unknown":
            # in a model any value is an unknown field; in a free mapping a word is no valid entry
            get_at(raw, path[:-1])[path[-1]] = draw(values) if path[:-1] not in FREE else draw(WORDS)
        else:
            delete_at(raw, path)
        named.append(expected)
    return yaml.safe_dump(raw), named


def names_one_of(found: str | None, fields: list[str]) -> bool:
    return found is not None and any(found == f or found.startswith(f + ".") for f in fields)


@FUZZ_KNOWN
@given(case=invalid_task_files())
def test_an_invalid_task_file_is_refused_naming_the_field(case, tmp_path):
    """Known-invalid mutations: the loader refuses the file, naming (one of) the mutated fields; `tasktune
    run` on it exits with code 2 and one error line naming the file and that field."""
    text, fields = case
    path = tmp_path / "task.yaml"
    path.write_text(text)
    with pytest.raises(TaskFileError) as refused:
        load_task(path)
    assert_one_line(refused.value, str(path))
    assert names_one_of(refused.value.field, fields), (refused.value.field, fields)
    code, _, err = tasktune_in_process(["run", str(path)], tmp_path)
    (line,) = error_lines(err)
    assert code == 2 and "Traceback" not in err
    assert line == f"error: {refused.value}"


# ------------------------------------------------------------------------------ --set overrides

PARAMETERS = {p: get_at(BASE, ("parameters", p)) for p in BASE["parameters"]}


@st.composite
def overrides(draw, invalid: bool):
    """1 to 3 --set items; valid ones set a parameter within its bounds. With `invalid`, at least one is
    known to be invalid: returns the items, {parameter: value} of the valid ones, and the fields the
    invalid ones would name."""
    items, applied, named = [], {}, []
    count = draw(st.integers(1, 3))
    bad_at = draw(st.integers(0, count - 1)) if invalid else -1
    for k in range(count):
        if k != bad_at and (not invalid or draw(st.booleans())):
            name = draw(st.sampled_from(sorted(PARAMETERS)))
            value = draw(st.floats(PARAMETERS[name]["low"], PARAMETERS[name]["high"]))
            items.append(f"{name}={value!r}")
            applied[name] = value
            continue
        kind = draw(st.sampled_from(["word", "parameter word", "out of bounds", "unknown", "no value"]))
        if kind == "word":
            path = dotted(draw(st.sampled_from(NUMBERS)))
            items.append(f"{path}={draw(WORDS)}")
        elif kind == "parameter word":
            path = draw(st.sampled_from(sorted(PARAMETERS)))
            items.append(f"{path}={draw(WORDS)}")
        elif kind == "out of bounds":
            path = draw(st.sampled_from(sorted(PARAMETERS)))
            bound = PARAMETERS[path][draw(st.sampled_from(["low", "high"]))]
            items.append(f"{path}={bound + draw(st.sampled_from([-1, 1])) * draw(st.floats(0.2, 10))}")
        elif kind == "unknown":
            path = dotted((*draw(st.sampled_from([m for m in MODELS if m])), "zz_" + draw(WORDS)))
            items.append(f"{path}=1")
        else:
            path = draw(st.sampled_from(sorted(PARAMETERS)))
            items.append(path)
        named.append(path)
        applied.pop(path, None)
    return items, applied, named


@FUZZ_KNOWN
@given(case=overrides(invalid=False))
def test_valid_set_overrides_are_applied(case):
    """Parameters set within their bounds: the task loads, and its defaults are the values given (the
    last one given for a parameter set twice)."""
    items, applied, _ = case
    task = load_task("peg-in-hole", items)
    assert {name: task.space[name].default for name in applied} == pytest.approx(applied)


@FUZZ_KNOWN
@given(case=overrides(invalid=True))
def test_an_invalid_set_override_is_refused_naming_the_field(case, tmp_path):
    """With one known-invalid item or more (a word for a number, a parameter out of its bounds, an unknown
    field, no value): refused, naming (one of) the invalid fields; `tasktune run --set ...` exits 2
    with that one error line."""
    items, _, fields = case
    with pytest.raises(TaskFileError) as refused:
        load_task("peg-in-hole", items)
    assert_one_line(refused.value)
    assert names_one_of(refused.value.field, fields), (refused.value.field, fields, items)
    code, _, err = tasktune_in_process(["run", "peg-in-hole", *sum((["--set", i] for i in items), [])], tmp_path)
    assert code == 2 and error_lines(err) == [f"error: {refused.value}"], err


@FUZZ
@given(items=st.lists(st.one_of(
    st.builds(lambda p, v: f"{dotted(p)}={v}", st.sampled_from(LOCATIONS),
              st.sampled_from(["1", "-1", "0", "1e9", "nan", "inf", "x", "[1, 2]", "{a: 1}", "", "null", "true"])),
    st.text(max_size=20)), max_size=3))
def test_any_set_overrides_are_applied_or_refused_in_one_line(items):
    """Anything after --set, valid or not: loaded, or refused in one line."""
    try:
        load_task("peg-in-hole", items)
    except TaskTuneError as exc:
        assert_one_line(exc)


# ---------------------------------------------------------------------------- command arguments

MODEL = str(ROOT / "models" / "position")
UNIQUE = "{unique}"  # replaced by a fresh number in each command line: an output nobody wrote before
_fresh = itertools.count()


@dataclass(frozen=True)
class Arg:
    """A command's argument or option: token lists that are valid alone and with any other valid
    choice, and invalid ones, each with what the error line must name (any one of several texts)."""

    good: tuple[tuple[str, ...], ...] = ()
    bad: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...] = ()


def option(name: str, good=(), bad=(), fragment=None) -> Arg:
    """`name VALUE`; `bad` a list of values (the error names the option) or {value: what it names}."""
    bad = bad if isinstance(bad, dict) else {v: fragment or name for v in bad}
    as_tuple = lambda f: f if isinstance(f, tuple) else (f,)  # noqa: E731
    return Arg(tuple((name, v) for v in good), tuple(((name, v), as_tuple(f)) for v, f in bad.items()))


def flag(name: str, good: bool = True) -> Arg:
    """A flag: given (valid), or given a value (`--json=1`, which no flag takes)."""
    return Arg(((name,),) if good else (), (((f"{name}=1",), (name,)),))


def argument(good=(), bad=None) -> Arg:
    bad = bad or {}
    return Arg(tuple((v,) for v in good),
               tuple(((v,), f if isinstance(f, tuple) else (f,)) for v, f in bad.items()))


def tokens(*good) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(g) for g in good)


@dataclass(frozen=True)
class Command:
    """`args` by the command's own parameter names (`--seed`, `task`, ...). A cheap command runs for real
    when every value drawn is valid; any other always gets one invalid value, so it answers at once.
    `defaults` are added when their key is not drawn (small budgets); `always` keys are always drawn."""

    args: dict[str, Arg]
    cheap: bool = False
    defaults: dict[str, tuple[str, ...]] = field(default_factory=dict)
    always: tuple[str, ...] = ()
    extra: Arg | None = None  # unknown options and extra arguments (default EXTRA)


EXTRA = Arg(bad=((("--nope",), ("--nope",)), (("extra-argument",), ("extra-argument",))))  # for every command
PAIRS_GOOD = ["0.004,0", "sample", "none", "peg=0.001,-0.002", "0.01,-0.01"]
PAIRS_BAD = ["abc", "1,2,3", "nan,0", ",", "nope=0,0"]
TASKS = argument(["peg-in-hole", "task.yaml"], {"nope": "nope", "missing.yaml": "missing.yaml", "../etc": "../etc"})
SET_BAD = {"grasp.x=9": "grasp.x", "objects.peg.nope=1": "objects.peg.nope", "grasp.x=abc": "grasp.x",
           "=": "expected FIELD=VALUE", "zz=1": "zz"}
SEED = option("--seed", ["0", "7"], ["x", "-1", "1.5"])
JSON = flag("--json")
RAY = flag("--ray", good=False)  # a Ray started by the fuzzer: too slow; its runs are tested elsewhere
RAY_ADDRESS = option("--ray-address", bad=["nohost"])  # no HOST:PORT

COMMANDS = {
    "run": Command(cheap=True, always=("task",), args={
        "task": argument(["peg-in-hole", "peg-grasp", "task.yaml"],
                         {"nope": "nope", "missing.yaml": "missing.yaml", "../etc": "../etc"}),
        "--set": option("--set", ["grasp.x=0.004", "physics.solver_iterations=40"], SET_BAD),
        "--vision-error": option("--vision-error", PAIRS_GOOD, PAIRS_BAD),
        "--seed": SEED, "--json": JSON, "--forces": flag("--forces"), "--gui": Arg(bad=((("--gui",), ("--gui",)),)),
        "--video": option("--video", bad=["x.mp4", "x.png"]),  # a film takes seconds: tested in test_cli_run.py
        "--stills": option("--stills", bad=["x.jpg", "x"]),
        "--after": Arg(bad=((("--after", "close"), ("--after",)),  # without --stills
                            (("--stills", "s.png", "--after", "nope"), ("--after",)))),
        "--cell": option("--cell", ["pybullet"], ["nope"]),
        "--cell-file": option("--cell-file", bad={"missing.yaml": ("missing.yaml", "--cell-file")}),
        "--robot": option("--robot", bad={"127.0.0.9": "--robot"}),
        "--judge": option("--judge", ["truth", "observable"], ["sideways"]),
        "--dry-run": Arg(bad=((("--dry-run",), ("--dry-run",)),)),  # only with a Franka cell
    }),
    "optimize": Command(cheap=True, defaults={"--budget": ("--budget", "2"), "--out": ("--out", f"run-{UNIQUE}")},
                        args={
        "task": TASKS,
        "--optimizer": option("-o", ["random", "cma", "hill-climb", "bobyqa", "tpe"],
                              {"nope": "nope", "rl": "--model"}),
        "--seed": SEED, "--budget": option("--budget", ["1", "2"], ["0", "x"]),
        "--vision-error": option("--vision-error", PAIRS_GOOD, PAIRS_BAD),
        "--programming-error": option("--programming-error", ["none", "sample", "grasp.x=0.01"],
                                      ["grasp.q=1", "grasp.x=abc", "x"]),
        "--until": option("--until", ["success", "budget"], ["never"]),
        "--mode": option("--mode", ["joint", "stages", "actions"], ["sideways"]),
        "--batch": option("--batch", ["1", "2"], ["0", "x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--ray": RAY, "--ray-address": RAY_ADDRESS,
        "--set": option("--set", ["grasp.x=0.004"], SET_BAD),
        "--out": option("--out", [f"run-{UNIQUE}"], {"existing-run": "--resume", "bad.json": "bad.json"}),
        "--resume": option("--resume", bad={"missing-run": "missing-run"}),
        "--model": option("--model", bad={"missing": ("--model", "missing")}),
        "--warm-start": option("--warm-start", [MODEL], {"missing": "missing"}),
        "--action-model": option("--action-model", bad={"nope=x": "nope", "x": "--action-model"}),
        "--cell": option("--cell", ["pybullet"], ["nope"]),
        "--cell-file": option("--cell-file", bad={"missing.yaml": ("missing.yaml", "--cell-file")}),
        "--robot": option("--robot", bad={"127.0.0.9": "--robot"}),
        "--judge": option("--judge", ["truth", "observable"], ["sideways"]),
        "--json": JSON,
    }),
    "optimizers": Command(cheap=True, args={}),
    "cells": Command(cheap=True, args={}),
    "demo": Command(args={}),
    "train": Command(always=("model",), args={
        "model": argument(["position", "generic-position"], {"nope": "nope"}),
        "--steps": option("--steps", ["100"], ["0", "x", "-1"]),
        "--seed": option("--seed", ["0"], ["x", "1.5"]),
        "--out": option("--out", [f"train-{UNIQUE}"], {"bad.json": "bad.json"}),
        "--set": option("--set", ["learning_rate=0.0005"],
                        {"learning_rat=1": "learning_rat", "gamma=2": "gamma", "net_arch=[]": "net_arch",
                         "x": "--set"}),
    }),
    "evaluate": Command(cheap=True, always=("run_dir",), defaults={"--episodes": ("--episodes", "2")}, args={
        "run_dir": argument([MODEL], {"missing": "missing", ".": "no config.yaml"}),
        "--episodes": option("--episodes", ["1", "2"], ["0", "x"]),
        "--seed": SEED,
        "--sim": flag("--sim", good=False),  # PyBullet episodes take seconds: tested in test_training.py
        "--task": option("--task", bad={"peg-in-hole": "--task"}),  # the generalist's: test_generic_insertion.py
        "--vision-error": Arg(tokens(["--vision-error"], ["--no-vision-error"]),
                              ((("--vision-error=x",), ("--vision-error",)),)),
        "--cell": option("--cell", ["pybullet"], ["nope"]),
        "--cell-file": option("--cell-file", bad={"missing.yaml": ("missing.yaml", "--cell-file")}),
        "--robot": option("--robot", bad={"127.0.0.9": "--robot"}),
        "--json": JSON,
    }),
    "plot": Command(cheap=True, always=("path",), defaults={"--out": ("--out", "plots")}, args={
        "path": argument([MODEL], {MODEL + "-missing": "missing", ".": "no training logs", "bad.h5": "bad.h5"}),
        "--out": option("--out", ["plots"], {"bad.json": "bad.json"}),
    }),
    "ship": Command(always=("run_dir", "--out"), args={
        "run_dir": argument([MODEL], {"missing": "missing", ".": "no config.yaml"}),
        "--out": option("--out", [f"shipped-{UNIQUE}"], {"bad.json": "bad.json"}),
    }),
    "calibrate": Command(args={
        "--cases": option("--cases", ["50"], ["10", "x", "-1"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--write": flag("--write"),
        "--calibration": Arg(tokens(["--calibration", "cal.yaml", "--write"]),
                             ((("--calibration", "no/c.yaml"), ("--calibration",)),)),
        "--from-cases": option("--from-cases", ["cases.json"], {"missing.json": "missing.json", "bad.json": "not JSON",
                                                               "empty.json": "non-empty"}),
        "--cases-out": option("--cases-out", ["cases-out.json"], {"bad.json/x.json": "bad.json"}),
        "--json": JSON,
    }),
    "record": Command(always=("kind",), args={
        "kind": argument(["insertion"], {"nope": "nope"}),
        "--task": option("--task", ["peg-in-hole"], ["nope"], fragment="nope"),
        "--out": option("--out", [f"rec-{UNIQUE}.h5"],
                        {"bad.json": ("--resume", "--out"), "bad.json/x.h5": "bad.json"}),
        "--resume": option("--resume", bad={"missing.h5": ("missing.h5", "--resume"),
                                            "bad.json": ("not a readable HDF5", "--resume")}),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--ray": RAY, "--ray-address": RAY_ADDRESS,
        "--set": option("--set", ["forces.recordings.insertion.points=2"],
                        {"grasp.x=9": ("grasp.x", "--resume"),
                         "forces.recordings.insertion.span=0.2": ("does not fit", "--resume")}),
        "--cell": option("--cell", ["pybullet"], ["nope"]),
        "--json": JSON,
    }),
    "report": Command(args={
        "--out": option("--out", [f"report-{UNIQUE}"], {"bad.json": "bad.json"}),
        "--root": option("--root", ["report-root"], {"missing-root": "missing-root"}),
        "--benchmark": option("--benchmark", ["missing-bench"]),  # a benchmark not run yet: reported missing
        "--no-sim": flag("--no-sim"),
    }),
    "bench sim": Command(args={
        "--runs": option("--runs", ["3"], ["0", "1", "x"]),
        "--offsets": option("--offsets", ["10"], ["1", "x"]),
        "--cases": option("--cases", ["4"], ["0", "x"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--out": option("--out", [f"sim-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench optimizers": Command(args={
        "--task": option("--task", ["peg-in-hole"], ["nope"], fragment="nope"),
        "--runs": option("--runs", ["1"], ["0", "x"]),
        "--budget": option("--budget", ["1"], ["0", "x"]),
        "--optimizers": option("--optimizers", ["random", "cma:joint"],
                               {"nope": "nope", "cma:sideways": "sideways", ",": "--optimizers",
                                "rl+nope": ("--model", "nope")}),
        "--seed": option("--seed", ["0"], ["x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"bench-{UNIQUE}"]),
        "--model": option("--model", [MODEL]),  # read by the entries that need one (none here)
        "--action-models": option("--action-models", bad={"nope=x": "nope", "x": "--action-models"}),
        "--ray": RAY, "--ray-address": RAY_ADDRESS,
        "--judge": option("--judge", ["truth"], ["sideways"]),
        "--cell": option("--cell", ["pybullet"], ["nope"]),
    }),
    # an extra argument would be another model to measure: only an unknown option
    "bench rl": Command(always=("run_dirs",), extra=Arg(bad=((("--nope",), ("--nope",)),)), args={
        "run_dirs": argument([MODEL], {"missing": "missing", ".": "no config.yaml"}),
        "--episodes": option("--episodes", ["2"], ["0", "x"]),
        "--sim-episodes": option("--sim-episodes", ["0"], ["-1", "x"]),
        "--out": option("--out", [f"rl-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench soak": Command(args={
        "--executions": option("--executions", ["10"], ["0", "x"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"soak-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench zoo": Command(args={
        "--steps": option("--steps", ["100"], ["0", "x"]),
        "--seeds": option("--seeds", ["0", "0,1"], ["x", ",", "-1"]),
        "--episodes": option("--episodes", ["3"], ["0", "x"]),
        "--out": option("--out", [f"zoo-{UNIQUE}"]), "--json": JSON,
        "--reward-offset": option("--reward-offset", ["0", "-1.5"], ["x", "nan"]),
        "--algo": option("--algo", ["td3", "sac"], {"ppo": "--algo"}),
    }),
    "bench ablations": Command(args={
        "--only": option("--only", ["container-memory", "container-memory,forces-joint-recording"],
                         {"nope": "nope", ",": "--only"}),
        "--steps": option("--steps", ["100"], ["0", "x"]),
        "--seeds": option("--seeds", ["0", "0,1"], ["x", ",", "-1"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"ablations-{UNIQUE}"]), "--json": JSON,
    }),
    "bench seeds": Command(args={
        "--models": option("--models", ["position", "position,grasp-forces"], {"nope": "nope", ",": "--models"}),
        "--seeds": option("--seeds", ["0", "0,1"], ["x", ",", "-1"]),
        "--steps": option("--steps", ["100"], ["0", "x"]),
        "--episodes": option("--episodes", ["3"], ["0", "x"]),
        "--sim-episodes": option("--sim-episodes", ["0"], ["-1", "x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"seeds-{UNIQUE}"]), "--json": JSON,
    }),
    "bench difficulty": Command(args={
        "--out": option("--out", [f"difficulty-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench record": Command(args={
        "--task": option("--task", ["peg-in-hole"], ["nope"], fragment="nope"),
        "--kinds": option("--kinds", ["insertion"], {",": "--kinds", "nope": "nope"}),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--set": option("--set", ["forces.recordings.insertion.points=2"], {"grasp.x=9": "grasp.x"}),
        "--out": option("--out", [f"recordings-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench judges": Command(args={
        "--executions": option("--executions", ["2"], ["0", "x"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--out": option("--out", [f"judges-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench transfer": Command(args={
        "--scenarios": option("--scenarios", ["1"], ["0", "x"]),
        "--budget": option("--budget", ["1"], ["0", "x"]),
        "--force-budget": option("--force-budget", ["1"], ["0", "x"]),
        "--dynamics": option("--dynamics", ["0.2"], ["0", "x", "2", ","]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--out": option("--out", [f"transfer-{UNIQUE}"]), "--json": JSON,
    }),
    "bench production": Command(args={
        "--parts": option("--parts", ["1"], ["0", "x"]),
        "--runs": option("--runs", ["1"], ["0", "x"]),
        "--noise": option("--noise", ["0.0005"], ["-1", "x", "0.01"]),
        "--budget": option("--budget", ["1"], ["0", "x"]),
        "--entries": option("--entries", ["programmed"], ["nope", ","]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"production-{UNIQUE}"]), "--json": JSON,
    }),
    "bench generalist": Command(args={
        "--model": option("--model", bad={"missing": "missing"}),
        "--task": option("--task", bad={"missing.yaml": "missing.yaml"}),
        "--episodes": option("--episodes", ["1"], ["0", "x"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"generalist-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench baselines": Command(args={
        "--episodes": option("--episodes", ["1"], ["0", "x"]),
        "--out": option("--out", [f"baselines-{UNIQUE}.json"]), "--json": JSON, "--sim": flag("--sim"),
        "--models": option("--models", ["position"], ["nope", ","]),
        "--sim-episodes": option("--sim-episodes", ["0"], ["-1", "x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
    }),
    "bench conditions": Command(args={
        "--models": option("--models", ["insertion-forces"], {",": "--models"}),
        "--sim-episodes": option("--sim-episodes", ["1"], ["0", "x"]),
        "--workers": option("--workers", ["1"], ["0", "x"]),
        "--out": option("--out", [f"conditions-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench search": Command(args={
        "--error": option("--error", ["0.004"], ["-1", "x", "0.5"]),
        "--scenarios": option("--scenarios", ["1"], ["0", "x"]),
        "--seed": option("--seed", ["0"], ["x"]),
        "--out": option("--out", [f"search-{UNIQUE}.json"]), "--json": JSON,
    }),
    "bench scaling": Command(args={
        "--backends": option("--backends", ["pool"], ["nope", ","]),
        **{name: option(name, ["1"], ["0", "x"]) for name in ("--executions", "--runs", "--budget", "--points")},
        "--out": option("--out", [f"scaling-{UNIQUE}.json"]), "--json": JSON,
    }),
}


def click_commands() -> dict[str, list[str]]:
    """Every command of `tasktune --help` and `tasktune bench --help`, with its parameters' names."""
    import typer.main

    from tasktune.cli import app

    found = {}

    def walk(command, prefix):
        if hasattr(command, "commands"):
            for name, sub in command.commands.items():
                walk(sub, [*prefix, name])
        else:
            found[" ".join(prefix)] = [p.opts[0] for p in command.params]

    walk(typer.main.get_command(app), [])
    return found


def test_the_fuzzer_covers_every_argument_of_every_command():
    """A new command or option without its entry here fails this test (and so is never left unfuzzed);
    each entry has an invalid value (or, for a command without options, extra arguments)."""
    commands = click_commands()
    assert set(COMMANDS) == set(commands)
    for name, params in commands.items():
        assert set(COMMANDS[name].args) == set(params), name
        for param, arg in COMMANDS[name].args.items():
            assert arg.bad or arg.good, (name, param)


@st.composite
def command_lines(draw, name: str):
    """A command line of `name`, and what the error line may name: None when every value is valid."""
    command = COMMANDS[name]
    args = {**command.args, "(extra)": command.extra or EXTRA}
    keys = sorted(args)
    valid = command.cheap and draw(st.integers(0, 3)) == 0  # a quarter of a cheap command's lines run for real
    if valid:
        keys = [k for k in keys if args[k].good]
    chosen = set(draw(st.lists(st.sampled_from(keys), unique=True)) if keys else []) | set(command.always)
    picks = {}
    for key in sorted(chosen):
        arg = args[key]
        choices = [(t, None) for t in arg.good] + ([] if valid else list(arg.bad))
        picks[key] = draw(st.sampled_from(choices))
    if not command.cheap and all(f is None for _, f in picks.values()):
        key = draw(st.sampled_from([k for k in keys if args[k].bad]))
        picks[key] = draw(st.sampled_from(list(args[key].bad)))
    # arguments first (a word among them would be taken for one), then the options in any order, then
    # what is extra
    positional = [k for k in command.args if not k.startswith("-") and k in picks]
    options = draw(st.permutations(sorted(k for k in picks if k.startswith("-"))))
    order = [*positional, *options, *(["(extra)"] if "(extra)" in picks else [])]
    argv = name.split()
    for key in order:
        argv += [t.replace(UNIQUE, str(next(_fresh))) for t in picks[key][0]]
    for key, default in command.defaults.items():
        if key not in picks:
            argv += [t.replace(UNIQUE, str(next(_fresh))) for t in default]
    fragments = [f for _, fs in picks.values() if fs is not None for f in fs]
    return argv, fragments or None


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """Where the fuzzed commands run: a copy of the built-in task, files that are not what an option
    wants, a finished run to refuse overwriting, saved calibration cases, an empty report root."""
    directory = tmp_path_factory.mktemp("fuzz")
    (directory / "task.yaml").write_text(resources.files("tasktune.tasks").joinpath("peg-in-hole.yaml").read_text())
    (directory / "bad.json").write_text("{not json")
    (directory / "bad.h5").write_bytes(b"not hdf5")
    (directory / "empty.json").write_text(json.dumps({"fit": [], "check": [{"params": {}}]}))
    case = {"params": {n: PARAMETERS[n]["default"] for n in PARAMETERS}, "vision": [0.0, 0.0], "grasped": True,
            "collided": False, "inserted": True}
    (directory / "cases.json").write_text(json.dumps({"fit": [case], "check": [case]}))
    (directory / "existing-run").mkdir()
    (directory / "existing-run" / "runlog.jsonl").write_text("{}\n")
    (directory / "report-root").mkdir()
    return directory


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_command_arguments_fuzzed(name, workdir):
    """Random command lines: with an invalid value, exit code 2 and one error line naming (one of) the
    invalid values' options or what is wrong with them; with valid ones only (cheap commands), exit 0
    and, with --json, one JSON object on stdout. Never a traceback."""
    @settings(max_examples=20 if COMMANDS[name].cheap else 40, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(case=command_lines(name))
    def check(case):
        argv, fragments = case
        code, stdout, stderr = tasktune_in_process(argv, workdir)
        assert "Traceback" not in stderr + stdout, (argv, stderr[-2000:])
        if fragments is None:
            assert code == 0, (argv, stderr[-2000:])
            if "--json" in argv:
                json.loads(stdout)
        else:
            assert code == 2, (argv, code, stderr[-2000:])
            lines = error_lines(stderr)
            assert len(lines) == 1 and any(f in lines[0] for f in fragments), (argv, fragments, stderr)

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
    (["calibrate", "--calibration", "cal.yaml"], "only with --write"),
    (["bench", "sim", "--runs", "1"], "--runs"),
    (["bench", "optimizers", "--optimizers", "nope"], "unknown optimizer 'nope'"),
    (["bench", "optimizers", "--optimizers", "rl"], "needs --model"),
    (["bench", "optimizers", "--optimizers", "cma:sideways"], "unknown mode 'sideways'"),
    (["bench", "optimizers", "--task", "nope"], "nope"),
    (["bench", "rl", "missing"], "no such model directory"),
    (["bench", "scaling", "--backends", "nope"], "--backends"),
    (["bench", "zoo", "--seeds", "x"], "--seeds"),
    (["record", "--resume", "bad.json", "--out", "x.h5"], "no --out or --set"),
    (["nope"], "No such command"),
])
def test_each_command_s_bad_options_exit_2_in_one_line(argv, fragment, workdir):
    """One hand-picked bad value per kind of check (click's, the commands' own, the loaders'): exit code 2,
    one error line saying what is wrong."""
    code, out, err = tasktune_in_process(argv, workdir)
    assert "Traceback" not in err + out, (argv, err[-2000:])
    assert code == 2 and len(error_lines(err)) == 1, (argv, code, err)
    assert fragment in error_lines(err)[0], (argv, err)


@pytest.mark.parametrize("argv, fragment", [
    (["optimize", "--budget", "1", "--out", "bad.json"], "bad.json"),
    (["plot", MODEL, "--out", "bad.json"], "bad.json"),
    (["train", "position", "--steps", "100", "--out", "bad.json"], "bad.json"),
    (["ship", MODEL, "--out", "bad.json"], "bad.json"),
    (["record", "insertion", "--set", "forces.recordings.insertion.points=2", "--out", "bad.json/x.h5"], "bad.json"),
    (["optimize", "--budget", "1", "--ray-address", "nohost", "--out", "ray-run"], "--ray-address"),
    (["record", "insertion", "--set", "forces.recordings.insertion.points=2", "--ray-address", "nohost",
      "--out", "ray.h5"], "--ray-address"),
    (["bench", "optimizers", "--runs", "1", "--budget", "1", "--ray-address", "nohost", "--out", "ray-bench"],
     "--ray-address"),
], ids=["optimize-out-file", "plot-out-file", "train-out-file", "ship-out-file", "record-out-under-a-file",
        "optimize-ray-address", "record-ray-address", "bench-optimizers-ray-address"])
def test_an_unusable_output_path_or_ray_address_is_one_line(argv, fragment, workdir):
    """An --out that is an existing file (or lies under one), and a --ray-address that is not HOST:PORT:
    bad input like any other, one line naming it and exit code 2 (found by the fuzzer: a FileExistsError
    or ValueError traceback)."""
    code, out, err = tasktune_in_process(argv, workdir)
    assert "Traceback" not in err + out, (argv, err[-2000:])
    assert code == 2 and len(error_lines(err)) == 1 and fragment in error_lines(err)[0], (argv, code, err[-2000:])
