"""What an agent sees (Eq. 14-16), and the radar contacts that may follow it: pure functions of the World's arrays,
each (B, N, ...). The layout ids are ``marine_marl.layout``'s."""

from __future__ import annotations

import numpy as np

from marine_marl.layout import CONTACTS_LAYOUT, N_OS_STATE, OBS_LAYOUT, Layout


def observe(
    radar: np.ndarray,
    command: np.ndarray,
    heading_error: np.ndarray,
    d_target: np.ndarray,
    collided: np.ndarray,
    goal_distance_cap_nm: float,
    contacts: np.ndarray | None = None,
) -> np.ndarray:
    """(B, N, n_lines + 5): Eq. 15's radar lengths (nm) and Eq. 16's [δ (deg), v (kn), ψ error (deg), d (nm), D];
    then ``contacts`` (B, N, 3 n_lines), when given."""
    B, N, n = radar.shape
    obs = np.empty((B, N, n + N_OS_STATE + (0 if contacts is None else contacts.shape[-1])))
    obs[..., :n] = radar
    obs[..., n : n + 2] = command
    obs[..., n + 2] = np.degrees(heading_error)
    obs[..., n + 3] = np.minimum(d_target, goal_distance_cap_nm)
    obs[..., n + 4] = collided
    if contacts is not None:
        obs[..., n + N_OS_STATE :] = contacts
    return obs


def radar_contacts(
    radar_ship: np.ndarray, vel_kn: np.ndarray, heading: np.ndarray, bearings: np.ndarray, speed_limit_kn: float
) -> np.ndarray:
    """(B, N, 3 n_lines): per radar line, what ARPA tracking gives of the ship it sees (``radar_ship``, -1 for land or
    nothing): 1 for a ship (0 for land or nothing), then its velocity relative to the observer along the line,
    + closing (kn), then across it, + moving clockwise round the observer (kn), each clipped to ±``speed_limit_kn``
    (the bound of ``observation_bounds``, which a current could otherwise push past); 0 on lines that see no ship.
    Blocks of n_lines each."""
    B, N, n = radar_ship.shape
    out = np.zeros((B, N, 3, n))
    b, i, m = np.nonzero(radar_ship >= 0)  # the few lines that see a ship: computed there alone
    rel = vel_kn[b, radar_ship[b, i, m]] - vel_kn[b, i]  # (k, 2) east, north
    line = heading[b, i] + bearings[m]  # compass bearing of each line
    east, north = np.sin(line), np.cos(line)
    lim = speed_limit_kn
    out[b, i, 0, m] = 1.0
    out[b, i, 1, m] = np.clip(-(rel[:, 0] * east + rel[:, 1] * north), -lim, lim)
    out[b, i, 2, m] = np.clip(rel[:, 0] * north - rel[:, 1] * east, -lim, lim)  # the line turned 90° clockwise
    return out.reshape(B, N, 3 * n)


def observation_bounds(
    n_lines: int, range_nm: float, max_rudder_deg: float, max_speed_kn: float, goal_distance_cap_nm: float, contacts
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of ``observe``'s columns, shared by every ship (the largest vessel's limits; a contact's relative
    speed is at most twice the fastest ship's)."""
    r, s, n = max_rudder_deg, max_speed_kn, n_lines
    low = np.r_[np.zeros(n), -r, 0.0, -180.0, 0.0, 0.0]
    high = np.r_[np.full(n, range_nm), r, s, 180.0, goal_distance_cap_nm, 1.0]
    if contacts:
        low = np.r_[low, np.zeros(n), np.full(2 * n, -2.0 * s)]
        high = np.r_[high, np.ones(n), np.full(2 * n, 2.0 * s)]
    return low, high


def layout_of(n_lines: int, bounds: tuple[np.ndarray, np.ndarray], act_low, act_high, contacts: bool) -> Layout:
    """The layout a policy trained on these observations (``bounds``) and actions must have."""
    low, high = bounds
    name = CONTACTS_LAYOUT if contacts else OBS_LAYOUT
    return Layout(
        f"{name}:{n_lines}", len(low), 2, tuple(low.tolist()), tuple(high.tolist()), tuple(act_low), tuple(act_high)
    )
