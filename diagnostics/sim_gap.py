"""Diagnostic for the Peg-in-hole forces model's gap between its fictitious env and PyBullet (issue 20):
where, in PyBullet, does a model stop proposing the right move? (Written for the models trained on the
composed 1 mm recordings, the shipped source until the in-hand recordings replaced them.)

Each PyBullet episode (vision errors, as `evaluate --sim`) is replayed step by step in the fictitious env:
at every step the fictitious env is put in the PyBullet env's state (parameters, errors, memory) and shows,
noise-free, what the recording says the wrist would feel there. The model acts on both observations. Per
band of the peg's offset in the hand (the grasp offset's norm), the script reports how well each action
points at the correction that inserts the peg (cosine), and how far the two observations lie apart (mean
absolute difference of the features). `python diagnostics/sim_gap.py [--model DIR ...] [--episodes 30]
[--out FILE]`
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import gymnasium as gym
import numpy as np

import tasktune  # noqa: F401  (registers the env ids)
from tasktune.rl.evaluate import load_run
from tasktune.rl.ids import MAX_EPISODE_STEPS, sim_id

BANDS_MM = ((0, 3), (3, 6), (6, 10), (10, 30))  # the peg's offset in the hand, |(grasp.x, grasp.y)|


def cosine(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b) + 1e-9))


def replay(run_dir: Path, episodes: int, seed: int) -> list[dict]:
    """Every step of `episodes` PyBullet episodes: the grasp offset, both actions' alignment, the gap."""
    agent, config = load_run(run_dir)
    sim = gym.make(sim_id(config.env_id), max_episode_steps=MAX_EPISODE_STEPS, **config.env_kwargs)
    fictitious = gym.make(config.env_id, **{**config.env_kwargs, "force_noise": None}).unwrapped
    steps = []
    for episode in range(episodes):
        obs, _ = sim.reset(seed=seed + episode)
        env, trace, done = sim.unwrapped, [], False
        while not done:
            fictitious.params, fictitious.errors = env.params.copy(), {o: e.copy() for o, e in env.errors.items()}
            fictitious.remembered = [r.copy() for r in env.remembered]
            fictitious.last_features = fictitious.features(*fictitious.cell.measure(fictitious)[:2])
            recorded = fictitious.observe()
            action = agent.predict(obs, deterministic=True)[0]
            correction = env.correction()
            trace.append({"grasp_mm": float(np.linalg.norm(env.offset()[:2]) * 1000),
                          "pybullet": cosine(action, correction),
                          "recording": cosine(agent.predict(recorded, deterministic=True)[0], correction),
                          "gap": float(np.abs(obs - recorded).mean())})
            obs, _, terminated, truncated, info = sim.step(action)
            done = terminated or truncated
        steps += [{**s, "episode": episode, "success": bool(info["is_success"])} for s in trace]
        print(f"episode {episode}: {'success' if info['is_success'] else 'failure'} after {len(trace)} steps",
              flush=True)
    sim.close()
    return steps


def summary(steps: list[dict]) -> dict:
    episodes = {s["episode"]: s["success"] for s in steps}
    bands = []
    for low, high in BANDS_MM:
        inside = [s for s in steps if low <= s["grasp_mm"] < high]
        bands.append({"grasp_mm": [low, high], "steps": len(inside),
                      **{k: round(float(np.median([s[k] for s in inside])), 3) if inside else None
                         for k in ("pybullet", "recording", "gap")}})
    failing = [s for s in steps if not episodes[s["episode"]]]
    return {"episodes": len(episodes), "successes": sum(episodes.values()), "bands": bands,
            "failing_steps_beyond_6_mm": round(float(np.mean([s["grasp_mm"] >= 6 for s in failing])), 3)
            if failing else None,
            "succeeding_steps_beyond_6_mm": round(float(np.mean(
                [s["grasp_mm"] >= 6 for s in steps if episodes[s["episode"]]])), 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", type=Path, help="a trained run or shipped model (repeatable)")
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--seed", type=int, default=5000, help="the first episode's seed (neither training's nor bench rl's)")
    parser.add_argument("--out", type=Path, help="also write the summaries here (JSON)")
    args = parser.parse_args()
    results = {}
    for run_dir in args.model or [Path("models/peg-in-hole-forces")]:
        results[str(run_dir)] = result = summary(replay(run_dir, args.episodes, args.seed))
        print(f"{run_dir}: {result['successes']} of {result['episodes']} succeed in PyBullet")
        print("  peg off-centre | steps | action . correction, PyBullet's features | the recording's | gap")
        for band in result["bands"]:
            print(f"  {band['grasp_mm'][0]}-{band['grasp_mm'][1]} mm | {band['steps']} | {band['pybullet']} | "
                  f"{band['recording']} | {band['gap']}")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"command": "python diagnostics/sim_gap.py " + " ".join(
            f"--model {m}" for m in results) + f" --episodes {args.episodes} --seed {args.seed}",
            "models": results}, indent=1) + "\n")


if __name__ == "__main__":
    main()
