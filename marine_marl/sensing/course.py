"""The course the encounters are judged by: the circular mean of each ship's heading over the last
``EncounterConfig.course_window_s``, so that a ship yawing to and fro about a steady course keeps it (Rule 17) and is
judged by it (Rules 13-15). docs/model.md, "Judged by the course"."""

from __future__ import annotations

import numba
import numpy as np


def _sin_cos(angle) -> np.ndarray:
    """(2, ...) sine and cosine of ``angle`` (rad), for circular means."""
    return np.stack([np.sin(angle), np.cos(angle)])


class CourseLog:
    """The last ``steps`` headings of (B, N) ships, as sines and cosines; one step: the heading itself."""

    def __init__(self, steps: int, B: int, N: int):
        self.steps = steps
        self.log = np.zeros((steps, 2, B, N))  # (steps, [sin, cos], B, N)
        self._i = 0

    def reset(self, envs: np.ndarray, heading: np.ndarray) -> None:
        """The ships of the environments selected by ``envs`` (B,) have held ``heading`` (n_envs, N) all along."""
        self.log[:, :, envs] = _sin_cos(heading)

    def restart(self, b: int, i: int, heading: float) -> None:
        """Ship i of env b has held ``heading`` all along (a new ship entering)."""
        self.log[:, :, b, i] = _sin_cos(heading)

    def next_slot(self) -> int:
        """The slot of the log that this step's headings overwrite (``log_and_mean_env``)."""
        slot = self._i % self.steps
        self._i += 1
        return slot

    def course(self, heading: np.ndarray) -> np.ndarray:
        """Log this step's ``heading`` (B, N) and return the course (B, N), rad."""
        if self.steps == 1:
            return heading
        out = np.empty(self.log.shape[2:])
        _log_and_mean(self.log, self.next_slot(), np.ascontiguousarray(heading, np.float64), out)
        return out


@numba.njit(cache=True)
def _log_and_mean(log, slot, heading, out):
    for b in range(log.shape[2]):
        log_and_mean_env(b, log, slot, heading, out)


@numba.njit(cache=True)
def log_and_mean_env(b, log, slot, heading, out):
    """Write env ``b``'s ``heading`` sines and cosines into ``log[slot]``; ``out`` the circular mean over the log,
    its terms summed in slot order."""
    steps, N = log.shape[0], log.shape[3]
    for i in range(N):
        log[slot, 0, b, i], log[slot, 1, b, i] = np.sin(heading[b, i]), np.cos(heading[b, i])
        sin, cos = log[0, 0, b, i], log[0, 1, b, i]
        for k in range(1, steps):
            sin += log[k, 0, b, i]
            cos += log[k, 1, b, i]
        out[b, i] = np.arctan2(sin, cos)
