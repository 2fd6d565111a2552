"""What a recording shows: heat maps over the offset grid (peak lateral force, peak torque, outcome)
and how observable each offset axis is from the histories (the flat-finger question).

Observability: a k-nearest-neighbour regression (scikit-learn) predicts each axis's offset from a
point's wrench history, standardized per channel with 0.1 N / 0.005 N m of noise added, in 5-fold
cross-validation over the grid. R^2 is the share of the offset's variance the history explains
(1: fully observable, 0: no better than guessing the mean); RMSE is in mm.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .recording import FLAGS, open_recording, read_header

NOISE = np.array([0.1] * 3 + [0.005] * 3)


def load(path: Path) -> dict:
    with open_recording(path) as f:
        header = read_header(f, str(path))
        done = f["done"][:]
        data = {"header": header, "done": done, "offsets": f["offsets"][...],
                "outcome": {flag: f[f"outcome/{flag}"][...] for flag in FLAGS},
                "forces": {p: f[f"forces/{p}"][...].astype(float) for p in header.phases},
                "durations": {p: f[f"durations/{p}"][...].astype(float) for p in header.phases}}
    return data


def observability(data: dict, phases=None, mask=None, seed: int = 0) -> dict[str, dict[str, float]]:
    """Cross-validated R^2 and RMSE (mm) per axis of predicting the offset from the histories."""
    from sklearn.model_selection import KFold, cross_val_predict
    from sklearn.neighbors import KNeighborsRegressor

    rng = np.random.default_rng(seed)
    phases = phases or list(data["header"].phases)
    keep = data["done"] & (mask if mask is not None else True)
    parts = []
    for phase in phases:
        history = data["forces"][phase][keep]
        noisy = history + rng.normal(0.0, 1.0, history.shape) * NOISE
        scale = np.maximum(noisy.reshape(-1, 6).std(axis=0), 1e-6)
        parts.append((noisy / scale).reshape(len(noisy), -1))
        parts.append((data["durations"][phase][keep] / max(data["durations"][phase][keep].std(), 1e-6))[:, None])
    features = np.concatenate(parts, axis=1)
    offsets = data["offsets"][keep]
    folds = KFold(5, shuffle=True, random_state=seed)
    predicted = cross_val_predict(KNeighborsRegressor(5, weights="distance"), features, offsets, cv=folds)
    out = {}
    for j, name in enumerate(data["header"].grid.parameters):
        error = predicted[:, j] - offsets[:, j]
        out[name] = {"r2": float(1 - np.mean(error**2) / np.var(offsets[:, j])),
                     "rmse_mm": float(1000 * np.sqrt(np.mean(error**2))), "points": int(keep.sum())}
    return out


def heat_maps(path: Path, out: Path | None = None) -> tuple[Path, dict]:
    """Peak lateral force, peak torque and the outcome over the grid (2-D grids; the first two axes
    of a larger grid, the others at their values nearest zero), with the observability per axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = load(path)
    header = data["header"]
    grid, values = header.grid, header.grid.values * 1000
    offsets = data["offsets"]
    if len(grid.parameters) > 2:  # a slice through the grid point nearest the centre of the other axes
        nearest = grid.values[np.argmin(np.abs(grid.values))]
        centre = np.all(np.isclose(offsets[:, 2:], nearest), axis=1)
    else:
        centre = np.ones(len(offsets), dtype=bool)
    shape = (grid.points, grid.points)
    all_forces = np.concatenate([data["forces"][p] for p in header.phases], axis=1)
    lateral = np.linalg.norm(all_forces[:, :, :2], axis=2).max(axis=1)
    torque = np.linalg.norm(all_forces[:, :, 3:], axis=2).max(axis=1)
    outcome = np.where(data["outcome"]["success"], 3, np.where(data["outcome"]["grasped"], 2,
                                                                   np.where(data["outcome"]["collided"], 1, 0)))
    panels = [("peak lateral force |Fxy| (N)", lateral, "viridis"), ("peak torque |T| (N m)", torque, "magma"),
              ("outcome", outcome, matplotlib.colors.ListedColormap(["#c0392b", "#e67e22", "#2980b9", "#27ae60"]))]
    observable = observability(data)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4))
    extent = [values[0], values[-1], values[0], values[-1]]
    for ax, (title, value, cmap) in zip(axes, panels):
        image = value[centre].reshape(shape).T
        shown = ax.imshow(image, origin="lower", extent=extent, cmap=cmap,
                          vmin=0 if title == "outcome" else None, vmax=3 if title == "outcome" else None)
        ax.set_xlabel(f"{grid.parameters[0]} offset (mm)")
        ax.set_ylabel(f"{grid.parameters[1]} offset (mm)")
        ax.set_title(title)
        if title == "outcome":
            bar = fig.colorbar(shown, ax=ax, ticks=[0.4, 1.1, 1.9, 2.6])
            bar.ax.set_yticklabels(["missed", "collided", "grasped", "success"])
        else:
            fig.colorbar(shown, ax=ax)
    summary = ", ".join(f"{name}: R² {v['r2']:.2f} (RMSE {v['rmse_mm']:.1f} mm)" for name, v in observable.items())
    fig.suptitle(f"{path.name}: {header.kind} recording, {grid.size} points. Observable from the history: {summary}",
                 fontsize=9)
    fig.tight_layout()
    out = out or path.with_suffix(".png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out, observable


def is_grasp_recording(path: Path) -> bool:
    """A recording of a grasp alone (its name ends in `grasp`): the flat-finger question applies."""
    with open_recording(path) as f:
        return read_header(f, str(path)).kind.endswith("grasp")


def flat_finger_figure(path: Path, out: Path | None = None) -> tuple[Path, dict]:
    """The flat-finger question on a grasp recording: how well each axis of the grasp offset is
    recovered from the history where the part is held (cross-validated), and, for the least
    observable axis, the payload torque at rest that could still carry it (the held part's weight
    acts at the offset)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = load(path)
    header, grasped = data["header"], data["done"] & data["outcome"]["grasped"]
    names = header.grid.parameters
    held = observability(data, mask=grasped) if grasped.sum() >= 10 else {}
    everywhere = observability(data)
    offsets, phase = data["offsets"], next(iter(header.phases))
    at_rest = data["forces"][phase][:, -8:, 3:5].mean(axis=1)  # Tx, Ty at the end of the phase, part in hand
    weakest = min(range(len(names)), key=lambda j: held.get(names[j], everywhere[names[j]])["r2"])
    other = 1 - weakest if len(names) == 2 else weakest
    correlation = [abs(np.corrcoef(offsets[grasped, weakest], at_rest[grasped, c])[0, 1])
                   if grasped.sum() > 2 and at_rest[grasped, c].std() > 0 else 0.0 for c in range(2)]
    channel = int(np.argmax(correlation))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for j, name in enumerate(names):
        axes[0].bar(j - 0.2, everywhere[name]["r2"], 0.4, color="tab:grey", label="every point" if j == 0 else None)
        if name in held:
            axes[0].bar(j + 0.2, held[name]["r2"], 0.4, color="tab:blue", label="part held" if j == 0 else None)
    axes[0].set_xticks(range(len(names)), names)
    axes[0].set_ylim(min(0.0, *(v["r2"] for v in (*held.values(), *everywhere.values()))), 1)
    axes[0].set_ylabel("R² of the offset from the history")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"{path.name}: observable share of each grasp offset", fontsize=9)
    shown = axes[1].scatter(1000 * offsets[grasped, weakest], at_rest[grasped, channel],
                            c=1000 * offsets[grasped, other], s=8, cmap="coolwarm")
    fig.colorbar(shown, ax=axes[1], label=f"{names[other]} offset (mm)")
    axes[1].set_xlabel(f"{names[weakest]} offset (mm)")
    axes[1].set_ylabel(f"wrist {'xy'[channel].upper()} torque at rest, part in hand (N m)")
    axes[1].set_title(f"the least observable axis against the payload torque (|r| {correlation[channel]:.2f})",
                      fontsize=9)
    fig.tight_layout()
    out = out or path.with_name(path.stem + "-observability.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out, {"held": held, "everywhere": everywhere, "payload_correlation": float(correlation[channel])}


def draw(path: Path, out: Path | None = None) -> list[tuple[Path, dict[str, dict], str]]:
    """`tasktune plot RECORDING.h5`: its heat maps (and, for a grasp, the flat-finger figure), each picture
    with the observability it measured and where it was measured."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    picture, observable = heat_maps(path, out / f"{path.stem}.png" if out else None)
    drawn = [(picture, observable, "from the history")]
    if is_grasp_recording(path):
        picture, observable = flat_finger_figure(path, out / f"{path.stem}-observability.png" if out else None)
        drawn.append((picture, observable["held"], "where the part is held"))
    return drawn
