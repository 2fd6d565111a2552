"""Py-BOBYQA (Powell's quadratic-model trust-region method, NAG's implementation) under ask/tell.

Model-based derivative-free optimization is the standard tool for expensive low-dimensional
black boxes: it interpolates a quadratic model through 2n+1 points (n+1 as `bobyqa-linear`) and
steps within a trust region. Py-BOBYQA is a blocking solver that calls an objective function, so it runs in a
helper thread whose objective waits for `tell`; the hand-over is strictly sequential, so runs
stay deterministic. When the solver converges it restarts from the best point found. Py-BOBYQA (which
imports pandas and scipy.stats) is imported by the solver thread, not with the registry.
"""

from __future__ import annotations

import logging
import queue
import threading

import numpy as np

from .base import Optimizer

logging.getLogger("pybobyqa").setLevel(logging.WARNING)


class _Stop(Exception):
    """Raised inside the solver thread to end it when the optimizer is discarded."""


class BOBYQA(Optimizer):
    name = "bobyqa"

    def __init__(self, space, start, seed=0, rhobeg: float = 0.5, rhoend: float = 0.02, restart_gain: float = 0.002,
                 linear: bool = False):
        super().__init__(space, start, seed, rhobeg=rhobeg, rhoend=rhoend, restart_gain=restart_gain, linear=linear)
        self.scale = space.delta_max
        self.lower = (space.low - self.start) / self.scale
        self.upper = (space.high - self.start) / self.scale
        self._requests: queue.Queue = queue.Queue()
        self._replies: queue.Queue = queue.Queue()
        self._outstanding: np.ndarray | None = None
        self._known: dict[bytes, float] = {}  # the simulation is deterministic: repeats come from here
        self._restart_from = np.zeros(space.dim)
        self._thread: threading.Thread | None = None
        self._gave_up = False  # the solver found nothing new even at its widest radius
        # the model step of known curvature (_curvature_step): the solver's first points, what each was told,
        # and the solver's request held back while the step executes (set: the outstanding point is the step)
        self._design: list[bytes] = []
        self._curvature: dict[bytes, float | None] = {}
        self._stepped = False
        self._held: np.ndarray | None = None

    # ------------------------------------------------------------------ solver thread

    def _objective(self, z: np.ndarray) -> float:
        self._requests.put(np.array(z, dtype=float))
        value = self._replies.get()
        if value is None:
            raise _Stop
        return value

    def _solve_forever(self) -> None:
        """Solve, then restart around the best point. A restart that did not raise the best reward by
        `restart_gain` (2 mm of eq. 6 distance) doubles the next one's radius, so a local trap such
        as eq. (6)'s collision region (which pays for raising the grasp) is left, not polished."""
        import pybobyqa

        base = self.options["rhobeg"]
        widest = max(base, 0.5 * float(np.min(self.upper - self.lower)))
        rho, best = base, np.inf
        try:
            while True:
                seen = len(self._known)
                x0 = np.clip(self._restart_from, self.lower, self.upper)
                try:
                    result = pybobyqa.solve(
                        self._objective, x0, bounds=(self.lower, self.upper), rhobeg=min(rho, widest),
                        rhoend=self.options["rhoend"], maxfun=10_000, do_logging=False, npt=self._npt(),
                        user_params={"init.random_initial_directions": False, "restarts.use_restarts": False},
                    )
                    if result.x is not None:
                        self._restart_from = np.asarray(result.x, dtype=float)
                except (ValueError, np.linalg.LinAlgError):  # a degenerate model: restart wider
                    pass
                found = min(self._known.values()) if self._known else np.inf
                if len(self._known) == seen and rho > 4 * widest:  # nothing new even at the widest
                    self._requests.put(None)
                    return
                rho = base if found < best - self.options["restart_gain"] else rho * 2
                best = min(best, found)
        except _Stop:
            pass

    @property
    def fits_quadratic(self) -> bool:
        """Powell's 2n+1 points fit a quadratic (a place stage tells it the squared distance); n+1 fit
        only a plane, for which eq. (6)'s cone serves as well (on Table 3, 9 executions told the cone, 9.5 the
        squared distance)."""
        return not self.options["linear"]

    def _npt(self) -> int:
        """Interpolation points: Powell's 2n+1, or with `linear` the fewest a model needs, n+1. A stage of
        a peg-in-hole is nearly linear where it starts (its reward falls with the distance to the goal), so
        the n fewer design points are executions saved: on Table 3, a median of 9 instead of 12."""
        n = self.space.dim
        return n + 1 if self.options["linear"] else 2 * n + 1

    # ------------------------------------------------------------------ protocol

    def _ask(self, n):
        if self._thread is None and not self._gave_up:
            self._thread = threading.Thread(target=self._solve_forever, daemon=True)
            self._thread.start()
        if self._outstanding is not None:
            raise RuntimeError("BOBYQA is sequential: tell the last candidate before asking again")
        while True:  # points it has already seen (its start, a restart's centre) are answered here
            if self._held is not None:
                z, self._held = self._held, None
            else:
                z = None if self._gave_up else self._requests.get()
            if z is None:  # the solver gave up: sample around the best point instead
                self._thread, self._gave_up = None, True
                best = (self.best_x - self.start) / self.scale
                z = np.clip(best + self.rng.normal(0.0, self.options["rhobeg"], self.space.dim), self.lower, self.upper)
                break
            new = z.tobytes() not in self._known
            if new and (step := self._curvature_step()) is not None:  # executed first; the solver's request waits
                self._held, z = z, step
                break
            if not self._stepped and z.tobytes() not in self._design:
                self._design.append(z.tobytes())
            if new:
                break
            self._replies.put(self._known[z.tobytes()])
        self._outstanding = z
        return [self.start + self.scale * z]

    def _curvature_step(self) -> np.ndarray | None:
        """When every point the solver has asked for so far was told a squared horizontal distance of known
        curvature k (a pick or place stage's reward), the paraboloid's top follows from fewer points than
        the solver's 2n+1: reward = c + g.z - k * sum((scale * z)^2) over the horizontal parameters, and c
        and g are determined once the points span the horizontal axes (and any other axis they vary). The
        step goes to the top, the other parameters staying where the solver started; the solver then goes
        on as if it had not been taken, so a step that misses costs one execution. None: not now; it is
        taken at most once per stage, before the solver's design has more than n+1 points."""
        n, h = self.space.dim, self.horizontal
        if self._stepped or not h.any() or not self._design:  # (the solver may move its start off a bound)
            return None
        told = [self._curvature.get(b) for b in self._design]
        if told[0] is None or any(k != told[0] for k in told) or len(self._design) > n + 1:
            self._stepped = True  # not a known paraboloid, or the solver's design went past n+1 points
            return None
        z = np.array([np.frombuffer(b) for b in self._design])
        varies = h | (np.ptp(z, axis=0) > 0)
        columns = np.hstack([np.ones((len(z), 1)), z[:, varies]])
        if len(z) < columns.shape[1] or np.linalg.matrix_rank(columns) < columns.shape[1]:
            return None  # not determined yet: the solver's next design point is awaited
        self._stepped = True
        lifted = -np.array([self._known[b] for b in self._design]) + (told[0] * (self.scale * z) ** 2)[:, h].sum(axis=1)
        slopes = np.zeros(n)
        slopes[varies] = np.linalg.lstsq(columns, lifted, rcond=None)[0][1:]
        step = z[0].copy()
        step[h] = slopes[h] / (2.0 * told[0] * self.scale[h] ** 2)
        step = np.clip(step, self.lower, self.upper)
        return None if step.tobytes() in self._known else step

    def _tell_start(self, x, trial):
        start = np.zeros(self.space.dim).tobytes()
        self._known[start], self._curvature[start] = -trial.reward, trial.curvature

    def _tell(self, candidates, trials):
        value = -trials[0].reward
        self._known[self._outstanding.tobytes()] = value
        self._curvature[self._outstanding.tobytes()] = trials[0].curvature
        self._outstanding = None
        # a step's result is not the solver's: it still waits on its own request (held)
        if self._held is None and not self._gave_up:
            self._replies.put(value)

    def close(self) -> None:
        if self._thread is not None and self._thread.is_alive():
            self._replies.put(None)
            self._thread.join(timeout=5)
        self._thread = None
