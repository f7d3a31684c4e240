"""The course the encounters are judged by: the circular mean of each ship's heading over the last
``EncounterConfig.course_window_s``, so that a ship yawing to and fro about a steady course keeps it (Rule 17) and is
judged by it (Rules 13-15). docs/model.md, "Judged by the course"."""

from __future__ import annotations

import numpy as np


def _sin_cos(angle) -> np.ndarray:
    """(2, ...) sine and cosine of ``angle`` (rad), for circular means."""
    return np.stack([np.sin(angle), np.cos(angle)])


class CourseLog:
    """The last ``steps`` headings of (B, N) ships, as sines and cosines; one step: the heading itself."""

    def __init__(self, steps: int, B: int, N: int):
        self.steps = steps
        self._log = np.zeros((steps, 2, B, N))
        self._i = 0

    def reset(self, envs: np.ndarray, heading: np.ndarray) -> None:
        """The ships of the environments selected by ``envs`` (B,) have held ``heading`` (n_envs, N) all along."""
        self._log[:, :, envs] = _sin_cos(heading)

    def restart(self, b: int, i: int, heading: float) -> None:
        """Ship i of env b has held ``heading`` all along (a new ship entering)."""
        self._log[:, :, b, i] = _sin_cos(heading)

    def course(self, heading: np.ndarray) -> np.ndarray:
        """Log this step's ``heading`` (B, N) and return the course (B, N), rad."""
        if self.steps == 1:
            return heading
        slot = self._log[self._i % self.steps]
        np.sin(heading, out=slot[0])
        np.cos(heading, out=slot[1])
        self._i += 1
        sin, cos = self._log.sum(axis=0)
        return np.arctan2(sin, cos)
