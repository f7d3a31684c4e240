"""Environmental disturbances (tau_w in Eq. 3): configuration.

Defaults are the verification values of Table 2; training runs in still water (§4.1), so each part is off unless a
scenario switches it on. Directions are compass degrees: wind and waves give where they come FROM (meteorological and
oceanographic practice), the current gives where it flows TOWARD (the usual way to state a set).
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StrictFloat


class _Strict(BaseModel):
    # no NaN or infinity (one NaN direction makes every observation NaN); StrictFloat: true is not 1, '35' not 35
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Wind(_Strict):
    enabled: bool = Field(False, description="Apply the mean wind force.")
    speed_ms: StrictFloat = Field(0.33, ge=0.0, le=60.0, description="Mean wind speed, m/s (Table 2).")
    direction_deg: StrictFloat = Field(35.0, description="Compass direction the wind comes from, deg (Table 2).")


class Waves(_Strict):
    enabled: bool = Field(False, description="Apply first-order oscillating and mean drift wave forces.")
    significant_height_m: StrictFloat = Field(
        0.18, ge=0.0, le=15.0, description="Significant wave height Hs, m (Table 2)."
    )
    period_s: StrictFloat = Field(8.0, gt=0.0, le=30.0, description="Peak wave period, s (Table 2).")
    direction_deg: StrictFloat = Field(35.0, description="Compass direction the waves come from, deg (Table 2).")


class Current(_Strict):
    enabled: bool = Field(False, description="Apply a uniform current.")
    speed_ms: StrictFloat = Field(0.0, ge=0.0, le=5.0, description="Current speed, m/s (the paper gives none).")
    direction_deg: StrictFloat = Field(0.0, description="Compass direction the current flows toward, deg.")


class Disturbances(_Strict):
    wind: Wind = Field(default_factory=Wind)
    waves: Waves = Field(default_factory=Waves)
    current: Current = Field(default_factory=Current)

    @classmethod
    def table2(cls) -> Disturbances:
        """The paper's verification weather: Table 2 wind and waves on, no current."""
        return cls(wind=Wind(enabled=True), waves=Waves(enabled=True))


# --- numbers for the dynamics ----------------------------------------------------------------------------------------
# The config above becomes one row of numbers per environment (``weather_array``); ``forces`` turns a row into
# body-frame loads inside the compiled dynamics. Earth vectors are (east, north) components.

G = 9.81  # m/s²

W_WIND_ON, W_WIND_E, W_WIND_N = 0, 1, 2  # wind velocity (toward), m/s
W_WAVE_ON, W_WAVE_A, W_WAVE_W, W_WAVE_K, W_WAVE_E, W_WAVE_N, W_WAVE_PHASE = 3, 4, 5, 6, 7, 8, 9
W_CUR_E, W_CUR_N = 10, 11  # current velocity, m/s; zero when off
N_WEATHER = 12


def weather_array(disturbances: Disturbances | None = None, n_envs: int = 1, seed: int = 0) -> np.ndarray:
    """(n_envs, N_WEATHER) rows for the dynamics; None is still water.

    The regular wave's phase at the local origin differs per environment, drawn from ``seed``: the same seed gives the
    same sea, bit for bit.
    """
    w = np.zeros((n_envs, N_WEATHER))
    if disturbances is None:
        return w
    d = disturbances
    if d.wind.enabled:
        toward = np.deg2rad(d.wind.direction_deg) + np.pi  # config gives where it comes from
        w[:, W_WIND_ON] = 1.0
        w[:, W_WIND_E] = d.wind.speed_ms * np.sin(toward)
        w[:, W_WIND_N] = d.wind.speed_ms * np.cos(toward)
    if d.waves.enabled:
        omega = 2.0 * np.pi / d.waves.period_s
        toward = np.deg2rad(d.waves.direction_deg) + np.pi
        w[:, W_WAVE_ON] = 1.0
        w[:, W_WAVE_A] = d.waves.significant_height_m / (2.0 * np.sqrt(2.0))  # same energy as the sea: a² = Hs²/8
        w[:, W_WAVE_W] = omega
        w[:, W_WAVE_K] = omega**2 / G  # deep-water dispersion
        w[:, W_WAVE_E] = np.sin(toward)
        w[:, W_WAVE_N] = np.cos(toward)
        w[:, W_WAVE_PHASE] = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n_envs)
    if d.current.enabled:
        toward = np.deg2rad(d.current.direction_deg)  # config gives where it flows toward
        w[:, W_CUR_E] = d.current.speed_ms * np.sin(toward)
        w[:, W_CUR_N] = d.current.speed_ms * np.cos(toward)
    return w
