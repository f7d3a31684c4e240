"""Heading keeping for scripted ships, matched to the vessel model and the decision interval.

A 7 m USV turns fast against a 5 s decision step (one step at full rudder from 14 kn turns it 114°), so a fixed-gain
PD would overshoot. Instead the rudder is the one that, held for the step, removes a fraction ``lambda_`` of the
heading error: ψ̇ ≈ K(U) δ with the yaw gain K measured on the vessel model (steady turn at a small rudder angle) and
scaled with speed, since the turning radius at a given rudder is nearly speed-independent (docs/model.md).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.units import KN, wrap_pi
from marine_marl.vessel import load_vessel_type


class AutopilotConfig(BaseModel):
    """The heading autopilot: a proportional rudder on the heading error, its gain K from a steady turn."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    lambda_: float = Field(0.5, gt=0.0, le=1.0, description="Fraction of the heading error removed per step.")
    calibration_rudder_deg: float = Field(2.0, gt=0.0, description="Rudder of the steady turn that measures K.")
    calibration_speed_kn: float = Field(14.0, gt=0.0, description="Speed of that turn, kn.")
    min_speed_kn: float = Field(1.0, gt=0.0, description="Below this the gain is taken at this speed.")


@cache
def yaw_gain(vessel: str, speed_kn: float, rudder_deg: float) -> float:
    """K = r / δ (1/s) of the vessel's steady turn at ``rudder_deg`` from ``speed_kn``."""
    from marine_marl.vessel.trials import turning_circle  # the trial harness pulls in the compiled dynamics

    tc = turning_circle(load_vessel_type(vessel), speed_kn, rudder_deg)
    r = tc.steady_speed_kn * KN / tc.steady_radius_m
    return r / math.radians(rudder_deg)


class Autopilot:
    """Rudder commands (deg) that steer each ship toward a wanted compass heading."""

    def __init__(self, vessels: np.ndarray, cfg: AutopilotConfig = AutopilotConfig()):
        self.cfg = cfg
        gains = {v: yaw_gain(v, cfg.calibration_speed_kn, cfg.calibration_rudder_deg) for v in np.unique(vessels)}
        # K per knot of speed, (B, N)
        self.k_per_kn = np.vectorize(gains.get)(vessels) / cfg.calibration_speed_kn

    def rudder_deg(self, heading, wanted, speed_kn, max_rudder_deg, dt_s) -> np.ndarray:
        error = wrap_pi(wanted - heading)
        k = self.k_per_kn * np.maximum(speed_kn, self.cfg.min_speed_kn)
        delta = np.degrees(self.cfg.lambda_ * error / (k * dt_s))
        return np.clip(delta, -max_rudder_deg, max_rudder_deg)
