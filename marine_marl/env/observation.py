"""What an agent sees (Eq. 14-16), and the radar contacts that may follow it; their bounds and the layout a trained
policy must fit (ids from ``marine_marl.layout``); what a controller sees (``ShipView``). Arrays (B, N, ...)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np

from marine_marl.controllers.base import ShipView
from marine_marl.env.config import EnvConfig
from marine_marl.layout import (
    CONTACTS_LAYOUT,
    CRITIC_SHIP_FEATURES,
    N_OS_STATE,
    OBS_LAYOUT,
    Layout,
    critic_state_dim,
    has_contacts,
)
from marine_marl.sensing.encounter import Encounter
from marine_marl.units import ms_to_kn, wrap_pi

if TYPE_CHECKING:
    from marine_marl.env.world import World


class Observer:
    """The observation of a World's ships, built from its static parts: the radar lines of ``cfg`` and the vessels'
    limits (B, N). ``contacts`` None everywhere below means ``cfg.contacts``."""

    def __init__(self, cfg: EnvConfig, bearings: np.ndarray, max_rudder_deg: np.ndarray, max_speed_kn: np.ndarray):
        self.cfg, self.bearings, self.n_lines = cfg, bearings, cfg.radar.n_lines
        self.max_rudder, self.max_speed = float(max_rudder_deg.max()), float(max_speed_kn.max())
        r, v = float(max_rudder_deg.min()), float(max_speed_kn.min())
        self.act_low, self.act_high = (-r, 0.0), (r, v)  # the box every ship's action fits

    def _contacts(self, contacts: bool | None) -> bool:
        return self.cfg.contacts if contacts is None else contacts

    def observe(self, w: World, contacts: bool | None = None) -> np.ndarray:
        """(B, N, n_lines + 5): Eq. 15's radar lengths (nm) and Eq. 16's [δ (deg), v (kn), ψ error (deg), d (nm), D];
        with ``contacts``, then the 3 n_lines of ``radar_contacts``."""
        n = self.n_lines
        block = self.radar_contacts(w) if self._contacts(contacts) else None
        obs = np.empty((w.n_envs, w.n_ships, n + N_OS_STATE + (0 if block is None else block.shape[-1])))
        cap = self.cfg.goal_distance_cap_nm
        _own_observation(w.radar, w.command, w.heading_error, w.d_target, cap, w.collided, obs)
        if block is not None:
            obs[..., n + N_OS_STATE :] = block
        return obs

    def radar_contacts(self, w: World) -> np.ndarray:
        """(B, N, 3 n_lines): per radar line, what ARPA tracking gives of the ship it sees (``w.radar_ship``, -1 for
        land or nothing): 1 for a ship (0 for land or nothing), then its velocity relative to the observer along the
        line, + closing (kn), then across it, + moving clockwise round the observer (kn), each clipped to twice the
        fastest ship's speed (the bound of ``bounds``, which a current could otherwise push past); 0 on lines that see
        no ship. Blocks of n_lines each."""
        B, N, n = w.radar_ship.shape
        out = np.zeros((B, N, 3, n))
        b, i, m = np.nonzero(w.radar_ship >= 0)  # the few lines that see a ship: computed there alone
        rel = w.vel_kn[b, w.radar_ship[b, i, m]] - w.vel_kn[b, i]  # (k, 2) east, north
        line = w.heading[b, i] + self.bearings[m]  # compass bearing of each line
        east, north = np.sin(line), np.cos(line)
        lim = 2.0 * self.max_speed
        out[b, i, 0, m] = 1.0
        out[b, i, 1, m] = np.clip(-(rel[:, 0] * east + rel[:, 1] * north), -lim, lim)
        out[b, i, 2, m] = np.clip(rel[:, 0] * north - rel[:, 1] * east, -lim, lim)  # the line turned 90° clockwise
        return out.reshape(B, N, 3 * n)

    def critic_state(self, w: World, n_ships: int) -> np.ndarray:
        """(B, N, ``critic_state_dim(n_ships)``) in [-1, 1]: what a centralised critic (MAPPO) sees of each ship's
        situation beyond her observation, MAPPO's agent-specific global state. The episode's elapsed share
        (2 steps / max_steps - 1), then her ``n_ships`` nearest other ships that sail, nearest first, absent ones
        zero: present 1; position forward and to starboard of her bow and velocity relative to hers, likewise, over
        the radar range and twice the fastest ship's speed (clipped); the other's heading relative to hers (cos,
        sin); the other's heading error to her own route point over π (her intention); and the encounter she holds
        with the other (one flag per ``Encounter`` but NONE)."""
        B, N = w.n_envs, w.n_ships
        k = min(n_ships, N - 1)
        pair = w.active[:, :, None] & w.active[:, None, :] & ~np.eye(N, dtype=bool)
        order = np.argsort(np.where(pair, w.report.range_nm, np.inf), axis=-1, kind="stable")[..., :k]  # (B, N, k)

        def of_other(a):  # (B, N, N) pair array or (B, N) per-ship array of the other, at the sorted slots
            a = a if a.ndim == 3 else np.broadcast_to(a[:, None, :], (B, N, N))
            return np.take_along_axis(a, order, -1)

        present = of_other(pair)
        rng, brg = of_other(w.report.range_nm), of_other(w.report.rel_bearing)
        rel_heading = of_other(w.heading) - w.heading[..., None]
        sin_h, cos_h = np.sin(w.heading)[..., None], np.cos(w.heading)[..., None]
        rel_e = of_other(w.vel_kn[..., 0]) - w.vel_kn[..., 0][..., None]
        rel_n = of_other(w.vel_kn[..., 1]) - w.vel_kn[..., 1][..., None]
        r, v = self.cfg.radar.range_nm, 2.0 * self.max_speed
        encounter = of_other(w.enc_state.encounter)[..., None] == np.arange(1, len(Encounter))
        ships = np.concatenate(
            [
                np.stack(
                    [
                        np.ones_like(rng),
                        rng * np.cos(brg) / r,
                        rng * np.sin(brg) / r,
                        (rel_e * sin_h + rel_n * cos_h) / v,  # forward: along her heading
                        (rel_e * cos_h - rel_n * sin_h) / v,  # to starboard: her heading turned 90° clockwise
                        np.cos(rel_heading),
                        np.sin(rel_heading),
                        wrap_pi(of_other(w.heading_error)) / np.pi,
                    ],
                    axis=-1,
                ),
                encounter,
            ],
            axis=-1,
        )
        ships = np.where(present[..., None], np.clip(ships, -1.0, 1.0), 0.0)
        out = np.zeros((B, N, critic_state_dim(n_ships)))
        out[..., 0] = 2.0 * np.minimum(w.steps / w.max_steps, 1.0)[:, None] - 1.0
        out[..., 1 : 1 + k * CRITIC_SHIP_FEATURES] = ships.reshape(B, N, -1)
        return out

    def bounds(self, contacts: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of ``observe``'s columns, shared by every ship (the largest vessel's limits; a contact's
        relative speed is at most twice the fastest ship's)."""
        r, s, n = self.max_rudder, self.max_speed, self.n_lines
        low = np.r_[np.zeros(n), -r, 0.0, -180.0, 0.0, 0.0]
        high = np.r_[np.full(n, self.cfg.radar.range_nm), r, s, 180.0, self.cfg.goal_distance_cap_nm, 1.0]
        if self._contacts(contacts):
            low = np.r_[low, np.zeros(n), np.full(2 * n, -2.0 * s)]
            high = np.r_[high, np.ones(n), np.full(2 * n, 2.0 * s)]
        return low, high

    def layout(self, contacts: bool | None = None) -> Layout:
        """The layout a policy trained on ``observe(contacts)`` and this action box must have."""
        contacts = self._contacts(contacts)
        low, high = self.bounds(contacts)
        name = CONTACTS_LAYOUT if contacts else OBS_LAYOUT
        return Layout(
            f"{name}:{self.n_lines}",
            len(low),
            2,
            tuple(low.tolist()),
            tuple(high.tolist()),
            self.act_low,
            self.act_high,
        )

    def layout_named(self, name: str) -> Layout:
        """The layout of the kind (radar contacts or not) that the layout id ``name`` names."""
        return self.layout(has_contacts(name))

    def view(self, w: World) -> ShipView:
        """What the controllers see of ``w``'s ships after the last step; the observation only where a trained policy
        drives (with the radar contacts if one of them reads them)."""
        return ShipView(
            dt_s=w.dt_s,
            pos=w.pos,
            heading=w.heading,
            yaw_rate=w.state.r,
            speed_kn=ms_to_kn(w.state.u),
            target=w.target,
            leg_start=w.leg_start,
            hold_heading=w.hold_heading,
            hold_speed_kn=w.hold_speed_kn,
            max_rudder_deg=w.max_rudder_deg,
            max_speed_kn=w.max_speed_kn,
            active=w.active,
            radar_nm=w.radar,
            encounters=w.report,
            encounter=w.enc_state.encounter,
            observation=self.observe(w, w.view_contacts) if w.learned.any() else None,
        )


@numba.njit(cache=True)
def _own_observation(radar, command, heading_error, d_target, d_cap, collided, obs):
    """Eq. 15-16 into obs[..., :n_lines + 5], in one pass (a step of a few ships is mostly such plumbing)."""
    n = radar.shape[2]
    for b in range(radar.shape[0]):
        for i in range(radar.shape[1]):
            obs[b, i, :n] = radar[b, i]
            obs[b, i, n], obs[b, i, n + 1] = command[b, i, 0], command[b, i, 1]
            obs[b, i, n + 2] = np.degrees(heading_error[b, i])
            obs[b, i, n + 3] = np.minimum(d_target[b, i], d_cap)
            obs[b, i, n + 4] = 1.0 if collided[b, i] else 0.0
