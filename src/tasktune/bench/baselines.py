"""`tasktune bench baselines`: every shipped model's environment under policies that learned nothing
(the zero action, uniform random actions, and for a force model its recording read backwards) beside
the model itself, on the same seeded episodes, so that a model's success rate reads against what its
environment gives away. With `sim`, the recording read backwards also executes in PyBullet, on the very
episodes `bench rl` measured each force model on there (the same seeds and count, read from rl.json), and
the zero action and random actions execute in each model's PyBullet twin on the first `sim_episodes` of
them. Those two read no model, so a twin several models share is measured once, and each twin's result is
kept the moment it exists: an interrupted run, or one re-run, measures only the twins missing."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym

from ..errors import TaskTuneError
from ..optim.progress import progress_bar
from ..paths import MODELS, RESULTS
from ..rl.baselines import BASELINES, NearestRecordedPolicy, reads_one_recording
from ..rl.evaluate import evaluate_agent, load_config, load_run, sim_twin
from ..rl.ids import EVALUATION_SEED
from .intervals import number, percent, rate_cell
from .rl_models import measured_in_pybullet, replace_rows
from .trainings import each_done

MODEL_NAMES = ("position", "generic-position", "grasp-forces", "insertion-forces", "peg-in-hole-forces",
               "peg-in-hole-forces-cloned", "peg-in-hole-forces-twin", "assembly-container-insertion",
               "assembly-hexagon-insertion", "assembly-lid-insertion", "generic-insertion-forces")
SEED = EVALUATION_SEED  # the models' own evaluation episodes, in PyBullet too (bench rl)
NEAREST = "nearest"
UNTRAINED = tuple(BASELINES)  # the policies that learned nothing and read nothing: the zero action, random actions
SIM_EPISODES = 30  # of a twin's episodes, for the policies that learned nothing (about 0.9 s per assembly execution)


def policies_on(run_dir: Path, episodes: int, vision_error: bool) -> dict:
    """The model and each baseline on `episodes` fictitious episodes of the model's environment."""
    config = load_config(run_dir)
    kwargs = dict(config.env_kwargs) | {"vision_error": vision_error}
    probe = gym.make(config.env_id, **kwargs)
    agents = {"model": load_run(run_dir)[0]} | {name: make(probe, SEED) for name, make in BASELINES.items()}
    if reads_one_recording(probe):
        agents[NEAREST] = NearestRecordedPolicy(probe)
    results = {name: evaluate_agent(agent, config.env_id, kwargs, config.max_steps, episodes, SEED, where=str(run_dir))
               for name, agent in agents.items()}
    probe.close()
    return results


def nearest_in_pybullet(run_dir: Path, measured: dict, progress: bool = False) -> dict:
    """The recording read backwards in the model's PyBullet twin, on the episodes `measured` (the model's
    rl.json row) was measured on, beside the model's figures there."""
    config = load_config(run_dir)
    env_id, kwargs = sim_twin(config.env_id), dict(config.env_kwargs) | {"cell": "pybullet"}
    env = gym.make(env_id, **kwargs)
    try:
        nearest = evaluate_agent(NearestRecordedPolicy(env), env_id, kwargs, config.max_steps,
                                 measured["sim_episodes"], SEED, progress, where=str(run_dir))
    finally:
        env.close()
    model = {key: measured[f"sim_{key}"] for key in ("success_rate", "required_steps_median", "required_steps_max",
                                                    "required_steps_median_counting_failures")}
    model["success_rate_within_5"] = measured["sim_success_within_5"]
    return {"model": run_dir.name, "env_id": env_id, "episodes": measured["sim_episodes"], "seed": SEED,
            "vision_error": nearest["vision_error"], "trained_model": model, NEAREST: nearest}


def twin_of(run_dir: Path, episodes: int) -> dict:
    """What a policy that reads no model gets in a model's PyBullet twin depends on: the twin, its settings,
    the episode cap and the seeded episodes."""
    config = load_config(run_dir)
    return {"env_id": sim_twin(config.env_id), "env_kwargs": dict(config.env_kwargs) | {"cell": "pybullet"},
            "max_steps": config.max_steps, "episodes": episodes, "seed": SEED}


def untrained_in_pybullet(twin: dict, policy: str) -> dict:
    """One policy that learned nothing (the zero action, random actions) on a twin's seeded episodes."""
    env = gym.make(twin["env_id"], **twin["env_kwargs"])
    try:
        agent = BASELINES[policy](env, SEED)
    finally:
        env.close()
    result = evaluate_agent(agent, twin["env_id"], twin["env_kwargs"], twin["max_steps"], twin["episodes"], SEED,
                            where=twin["env_id"])
    return {key: result[key] for key in ("success_rate", "success_rate_within_5", "required_steps_median",
                                         "required_steps_max", "required_steps_median_counting_failures")}


def untrained_rows(models: list[str], root: Path, episodes: int, kept: list[dict], workers: int, progress: bool,
                   keep) -> list[dict]:
    """The zero action and random actions in the PyBullet twins of `models`: a row per twin, naming the
    models on it; a row of `kept` with the same twin is read. `keep(rows)` is called whenever a twin is done."""
    rows: list[dict] = []
    for name in models:
        twin = twin_of(root / name, episodes)
        row = next((r for r in rows if _twin_key(r) == twin), None)
        if row is None:
            old = next((r for r in kept if _twin_key(r) == twin and all(p in r for p in UNTRAINED)), None)
            rows.append(row := {**twin, "models": []} | ({p: old[p] for p in UNTRAINED} if old else {}))
        row["models"].append(name)
    calls = [(row, policy) for row in rows for policy in UNTRAINED if policy not in row]
    for k, result in each_done("policies that learned nothing, in PyBullet", untrained_in_pybullet,
                               [(_twin_key(row), policy) for row, policy in calls], workers, progress):
        row, policy = calls[k]
        row[policy] = result
        keep([r for r in rows if all(p in r for p in UNTRAINED)])
    return rows


def _twin_key(row: dict) -> dict:
    return {key: row[key] for key in ("env_id", "env_kwargs", "max_steps", "episodes", "seed")}


def run_baselines(episodes: int = 200, models: tuple[str, ...] = MODEL_NAMES, root: Path = MODELS,
                  out: Path = RESULTS / "baselines.json", progress: bool = True, sim: bool = False,
                  measured: Path = RESULTS / "rl.json", update: bool = False, sim_episodes: int = SIM_EPISODES,
                  workers: int = 1) -> dict:
    """`update`: `out`'s rows of `models` replaced by these, its other rows kept (one model re-measured
    without the others' 25 min). `sim_episodes` (with `sim`): each twin's episodes for the policies that
    learned nothing, `workers` of them at once; 0 measures none."""
    if update and not out.is_file():
        raise TaskTuneError(f"{out}: no such report to update (run `tasktune bench baselines` without --models first)")
    # the twins already measured: read again by a run in PyBullet, kept by an update
    kept = json.loads(out.read_text()).get("pybullet_untrained", []) if out.is_file() and (sim or update) else []
    rows, sim_rows = [], []
    in_pybullet = measured_in_pybullet(measured) if sim else {}  # read first: a missing file costs nothing
    with progress_bar("{task.description}", progress) as bar:
        job = bar.add_task("models x vision error", total=2 * len(models))
        for name in models:
            for vision in (False, True):
                results = policies_on(root / name, episodes, vision)
                rows.append({"model": name, "env_id": results["model"]["env_id"], "vision_error": vision,
                             **{f"{policy}_success_rate": r["success_rate"] for policy, r in results.items()},
                             **{f"{policy}_required_steps_median": r["required_steps_median"]
                                for policy, r in results.items()}})
                bar.advance(job)
        # the force models (those the recording read backwards applied to) that rl.json measured in PyBullet
        read_backwards = {r["model"] for r in rows if f"{NEAREST}_success_rate" in r}
        force = [n for n in models if n in in_pybullet and n in read_backwards]
        bar.update(job, total=2 * len(models) + len(force))
        for name in force:
            sim_rows.append(nearest_in_pybullet(root / name, in_pybullet[name]))
            bar.advance(job)
    report = {"episodes": episodes, "seed": SEED, "rows": rows} | ({"pybullet": sim_rows} if sim else {})
    if update:
        report = _merged(json.loads(out.read_text()), report)

    def keep(untrained: list[dict]) -> dict:
        untrained_now = replace_rows(kept, untrained, key=lambda r: json.dumps(_twin_key(r), sort_keys=True))
        written = report | ({"pybullet_untrained": untrained_now} if untrained_now else {})
        written["markdown"] = markdown(written)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(written, indent=2))
        return written

    if sim and sim_episodes:
        twins = [n for n in models if n in in_pybullet]
        return keep(untrained_rows(twins, root, sim_episodes, kept, workers, progress, keep))
    return keep([])


def _merged(old: dict, new: dict) -> dict:
    """`old` with each of its rows that `new` measured again replaced (a model's, per vision setting), a
    new model's rows put where a full run puts them (MODEL_NAMES' order); PyBullet rows likewise."""
    if old["episodes"] != new["episodes"]:
        raise TaskTuneError(f"the report to update has {old['episodes']} episodes per policy, not {new['episodes']}")
    order = {name: k for k, name in enumerate(MODEL_NAMES)}

    def in_order(rows: list[dict]) -> list[dict]:  # stable: a model's rows keep their vision order
        return sorted(rows, key=lambda r: order.get(r["model"], len(order)))

    rows = in_order(replace_rows(old["rows"], new["rows"], key=lambda r: (r["model"], r["vision_error"])))
    pybullet = in_order(replace_rows(old.get("pybullet", []), new.get("pybullet", [])))
    return old | {"rows": rows} | ({"pybullet": pybullet} if pybullet else {})


def _cell(rate: float | None, steps: float | None, episodes: int) -> str:
    """'42 % [35, 49] (4)'; one episode in 200 is '0.5 %', not '0 %'; '-' where the policy does not apply."""
    if rate is None:
        return "-"
    return rate_cell(rate, episodes) + ("" if steps is None else f" ({steps:g})")


def _pybullet_cell(r: dict, episodes: int) -> str:
    """'99 % [95, 100], median 2 (2 counting failures), max 9, 97 % within 5'; '0 % [0, 11], none succeeded
    (21 counting failures)'."""
    failures = f"({r['required_steps_median_counting_failures']:g} counting failures)"
    if r["required_steps_median"] is None:
        return f"{rate_cell(r['success_rate'], episodes)}, none succeeded {failures}"
    return (f"{rate_cell(r['success_rate'], episodes)}, median {number(r['required_steps_median'])} {failures}, "
            f"max {r['required_steps_max']}, {percent(r['success_rate_within_5'])} within 5")


def _section(note: str, header: list[str], rows: list[list[str]]) -> list[str]:
    """A sentence, then its table."""
    return (["", note, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(row) + " |" for row in rows])


def markdown(report: dict) -> str:
    lines = [f"Each model's fictitious environment, {report['episodes']} seeded episodes per policy (the same "
             "episodes for each): success rate with its Wilson 95 % interval (median required steps of the successful "
             "episodes, the first look counted). The nearest recorded history is a force model's recording read "
             "backwards: the recorded "
             "point whose noise-free features are nearest to those observed is taken for the offset, and the move "
             "to the recorded success is proposed (no training).", "",
             "| model | vision error | trained model | zero action | random actions | nearest recorded history |",
             "|---|---|---|---|---|---|"]
    for r in report["rows"]:
        lines.append(f"| {r['model']} | {'yes' if r['vision_error'] else 'no'} | "
                     + " | ".join(_cell(r.get(f"{p}_success_rate"), r.get(f"{p}_required_steps_median"),
                                        report["episodes"]) for p in ("model", "zero", "random", NEAREST)) + " |")
    if report.get("pybullet"):
        lines += _section("In PyBullet (each model's simulator-backed twin, vision errors), on the episodes `tasktune "
                          "bench rl` measured the model on (rl.json: the same seeds): the trained model and the nearest "
                          "recorded history. Success with its Wilson 95 % interval; required steps of the successes, "
                          "and with every failure counted at the episode cap.",
                          ["model", "episodes", "trained model", "nearest recorded history"],
                          [[r["model"], str(r["episodes"]), _pybullet_cell(r["trained_model"], r["episodes"]),
                            _pybullet_cell(r[NEAREST], r["episodes"])] for r in report["pybullet"]])
    if report.get("pybullet_untrained"):
        lines += _section("In PyBullet, the policies that learned nothing, in each model's twin (its settings: vision "
                          "errors for the force models), on the first episodes of those above (the same seeds). A twin "
                          "several models share is one row. The zero action executes the programmed parameters, "
                          "corrupted, again and again.",
                          ["twin", "models", "episodes", "zero action", "random actions"],
                          [[r["env_id"], ", ".join(r["models"]), str(r["episodes"])]
                           + [_pybullet_cell(r[p], r["episodes"]) for p in UNTRAINED]
                           for r in report["pybullet_untrained"]])
    return "\n".join(lines)
