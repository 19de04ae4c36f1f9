"""Fixed-lag Rauch-Tung-Striebel smoother of the lead filter: where the lead was ``lag`` seconds ago.

Pure numpy. The lead filter (lead/filter.py) records every accepted update here: the state and
covariance it predicted (x_k|k-1, P_k|k-1, with the gate widening and the braking re-opening it
applied), the transition F_k it predicted with, and the updated x_k|k, P_k|k. ``smoothed(lag)``
runs the RTS backward recursion (Rauch, Tung and Striebel 1965; Bar-Shalom, Li and Kirubarajan
2001, sec. 8.6) from the newest update back to the one ``lag`` seconds before it:

    C_k = P_k|k F_k+1' P_k+1|k^-1
    x_k|N = x_k|k + C_k (x_k+1|N - x_k+1|k)
    P_k|N = P_k|k + C_k (P_k+1|N - P_k+1|k) C_k'

Why (issue 14, docs/deviations.md): a constant-velocity filter fed positions alone lags a
turning lead; at 1 Hz / 3 m fixes its estimate runs 6-8 m outside each 60 deg corner of the
hexagon for about 5 s, and the breadcrumbs laid from it (a 12 s mean of the estimate) carried
that to the craft: cross-track RMS 1.6-2.3 m over seeds 1-6. The smoothed position at a lag
uses the fixes after it, which have seen the turn: the same breadcrumb points at a 4 s lag
were 1.4-1.7 m RMS from the true track (offline, same seeds). The craft follows 30-50 m
(6-10 s at 5 m/s) behind the lead, so a track that ends 4 s behind the lead costs nothing.
"""
from __future__ import annotations

import collections
from typing import Deque, NamedTuple, Optional

import numpy as np


class SmoothedPosition(NamedTuple):
    t: float                 # stamp of the smoothed fix [s]
    x: float                 # ENU east [m]
    y: float                 # ENU north [m]
    covariance: tuple        # 2x2 position covariance [m^2]


class _Step(NamedTuple):
    t: float
    x_pred: Optional[np.ndarray]      # x_k|k-1 (None at initialisation)
    p_pred: Optional[np.ndarray]      # P_k|k-1
    transition: Optional[np.ndarray]  # F_k: from the previous step's time to t
    x: np.ndarray                     # x_k|k
    p: np.ndarray                     # P_k|k


class FixedLagSmoother:
    """The filter's recent steps and the RTS recursion over them (module docstring).

    ``smoothed(lag)`` is a function of the recorded steps and the lag alone, so its result is
    kept until the next ``record`` / ``reset`` or another lag. The closed loop asks at every
    leash/lead publish (20 Hz) while the steps change only with accepted updates (a 2 Hz fix
    and its velocity); recomputing the recursion (a 4 x 4 inverse per step) at every ask was
    about a sixth of the Monte-Carlo's time (README, Measured).
    """

    def __init__(self, keep: float):
        self.keep = float(keep)           # history kept behind the newest step [s]
        self._steps: Deque[_Step] = collections.deque()
        self._revision = 0                # bumped whenever _steps changes
        self._memo = None                 # ((revision, lag), smoothed(lag)) of the last call

    def reset(self, t: float, x: np.ndarray, p: np.ndarray) -> None:
        """A (re-)initialised filter: nothing before it is smoothed across."""
        self._revision += 1
        self._steps.clear()
        self._steps.append(_Step(t, None, None, None, x.copy(), p.copy()))

    def record(self, t: float, x_pred: np.ndarray, p_pred: np.ndarray, transition: np.ndarray,
               x: np.ndarray, p: np.ndarray) -> None:
        """One accepted update of the filter at time t."""
        if not self._steps:
            self.reset(t, x, p)
            return
        self._revision += 1
        self._steps.append(_Step(t, x_pred.copy(), p_pred.copy(), transition.copy(), x.copy(), p.copy()))
        while len(self._steps) > 2 and self._steps[1].t < t - self.keep:
            self._steps.popleft()

    def smoothed(self, lag: float) -> Optional[SmoothedPosition]:
        """The smoothed position of the newest step at least ``lag`` [s] older than the newest
        step, or None while the history is shorter than the lag."""
        key = (self._revision, lag)
        if self._memo is None or self._memo[0] != key:
            self._memo = (key, self._smooth(lag))
        return self._memo[1]

    def _smooth(self, lag: float) -> Optional[SmoothedPosition]:
        """The RTS backward recursion of ``smoothed`` (module docstring)."""
        steps = self._steps
        if len(steps) < 2 or steps[-1].t - steps[0].t < lag:
            return None
        newest = steps[-1]
        xs, ps = newest.x, newest.p
        for k in range(len(steps) - 2, -1, -1):
            s, nxt = steps[k], steps[k + 1]
            try:
                gain = s.p @ nxt.transition.T @ np.linalg.inv(nxt.p_pred)
            except np.linalg.LinAlgError:
                return None
            xs = s.x + gain @ (xs - nxt.x_pred)
            ps = s.p + gain @ (ps - nxt.p_pred) @ gain.T
            if s.t <= newest.t - lag:
                cov = ((float(ps[0, 0]), float(ps[0, 1])), (float(ps[1, 0]), float(ps[1, 1])))
                return SmoothedPosition(s.t, float(xs[0]), float(xs[1]), cov)
        return None
