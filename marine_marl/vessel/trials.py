"""Manoeuvring trials of a vessel type (turning circle, zig-zag, stopping) beside the IMO MSC.137(76) criteria.

The criteria are written for ships of 100 m and over; for a 7 m USV they are a reference, not a pass mark. Each trial
starts on a steady straight course, heading north from the origin in still water, and holds the commanded speed
through the speed loop, as the ship does in the environment. Trials step at 0.05 s so that the zig-zag's rudder
reverses within a fraction of a degree of the switching heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from marine_marl.units import kn_to_ms, ms_to_kn, wrap_pi
from marine_marl.vessel.dynamics import ShipState, step, vessel_params
from marine_marl.vessel.vessel_type import VesselType

TRIAL_DT_S = 0.05
SPEEDS_KN = (14.0, 20.0)  # the paper's cruising speed outside the action area (§3.3.2) and the maximum
_MAX_TIME_S = 600.0


@dataclass
class Track:
    """Samples of one trial: time (s), position (m, x east / y north), heading change from the start (rad, unwrapped,
    positive to starboard), u, v (m/s), r (rad/s), rudder (rad) and distance run (m)."""

    t: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    turn: list[float] = field(default_factory=list)
    u: list[float] = field(default_factory=list)
    v: list[float] = field(default_factory=list)
    r: list[float] = field(default_factory=list)
    delta: list[float] = field(default_factory=list)
    run: list[float] = field(default_factory=list)

    def array(self, name: str) -> np.ndarray:
        return np.asarray(getattr(self, name))

    def at_turn(self, name: str, turn: float) -> float:
        """Value of ``name`` where the heading change first reaches ``turn`` (same sign), interpolated."""
        h = np.asarray(self.turn) * math.copysign(1.0, turn)
        i = int(np.argmax(h >= abs(turn)))
        if h[i] < abs(turn):
            return math.nan
        f = (abs(turn) - h[i - 1]) / (h[i] - h[i - 1])
        vals = getattr(self, name)
        return vals[i - 1] + f * (vals[i] - vals[i - 1])


def _simulate(vt: VesselType, speed_kn: float, control, stop) -> Track:
    """Run one ship from a steady straight course; control(track) -> (rudder rad, speed m/s); stop(track) -> bool."""
    params = vessel_params(vt)
    s = ShipState.create(1, 1, u=kn_to_ms(speed_kn))
    tr = Track()
    last_psi = [0.0]

    def record(t):
        x, y, psi = float(s.x[0, 0]), float(s.y[0, 0]), float(s.psi[0, 0])
        turn = tr.turn[-1] + float(wrap_pi(psi - last_psi[0])) if tr.t else 0.0
        run = tr.run[-1] + math.hypot(x - tr.x[-1], y - tr.y[-1]) if tr.t else 0.0
        last_psi[0] = psi
        for name, val in (
            ("t", t),
            ("x", x),
            ("y", y),
            ("turn", turn),
            ("u", s.u[0, 0]),
            ("v", s.v[0, 0]),
            ("r", s.r[0, 0]),
            ("delta", s.delta[0, 0]),
            ("run", run),
        ):
            getattr(tr, name).append(float(val))

    record(0.0)
    t = 0.0
    while not stop(tr) and t < _MAX_TIME_S:
        rudder, speed = control(tr)
        step(s, params, rudder, speed, t, TRIAL_DT_S, max_substep=TRIAL_DT_S)
        t += TRIAL_DT_S
        record(t)
    return tr


@dataclass
class TurningCircle:
    speed_kn: float
    rudder_deg: float  # positive: to starboard
    advance_m: float
    transfer_m: float
    tactical_diameter_m: float
    steady_radius_m: float
    steady_speed_kn: float
    track: Track


def turning_circle(vt: VesselType, speed_kn: float, rudder_deg: float | None = None) -> TurningCircle:
    """Full rudder (default: the vessel's maximum, to starboard) until the heading has changed by 720°."""
    rudder_deg = vt.max_rudder_deg if rudder_deg is None else rudder_deg
    side = math.copysign(1.0, rudder_deg)
    u0 = kn_to_ms(speed_kn)
    tr = _simulate(vt, speed_kn, lambda _: (math.radians(rudder_deg), u0), lambda tr: abs(tr.turn[-1]) >= 4 * math.pi)
    # the approach is along +y, so advance is y and transfer is x (to starboard positive, mirrored for port)
    return TurningCircle(
        speed_kn=speed_kn,
        rudder_deg=rudder_deg,
        advance_m=tr.at_turn("y", side * math.pi / 2),
        transfer_m=side * tr.at_turn("x", side * math.pi / 2),
        tactical_diameter_m=side * tr.at_turn("x", side * math.pi),
        steady_radius_m=math.hypot(tr.u[-1], tr.v[-1]) / abs(tr.r[-1]),
        steady_speed_kn=float(ms_to_kn(math.hypot(tr.u[-1], tr.v[-1]))),
        track=tr,
    )


@dataclass
class ZigZag:
    speed_kn: float
    angle_deg: float  # rudder angle = heading change that reverses it
    overshoots_deg: list[float]  # first, second, ...
    initial_turn_run_m: float  # distance run until the heading has changed by angle_deg
    track: Track


def zigzag(vt: VesselType, speed_kn: float, angle_deg: float, reversals: int = 4) -> ZigZag:
    """The angle/angle zig-zag: rudder to starboard, reversed each time the heading change reaches ±angle."""
    limit = math.radians(angle_deg)
    u0 = kn_to_ms(speed_kn)
    side = [1.0]
    switches: list[int] = []

    def control(tr):
        if side[0] * tr.turn[-1] >= limit:
            side[0] = -side[0]
            switches.append(len(tr.t) - 1)
        return side[0] * limit, u0

    def stop(tr):
        # done once the last reversal's overshoot has peaked: the heading turns back toward zero
        return len(switches) > reversals or (len(switches) == reversals and side[0] * (tr.turn[-1] - tr.turn[-2]) > 0)

    tr = _simulate(vt, speed_kn, control, stop)
    turn = tr.array("turn")
    bounds = switches + [len(turn)]
    overshoots = []
    for k in range(len(switches)):
        seg = turn[bounds[k] : bounds[k + 1]]
        peak = seg.max() if k % 2 == 0 else -seg.min()  # the first reversal comes while turning to starboard
        overshoots.append(math.degrees(peak) - angle_deg)
    return ZigZag(speed_kn, angle_deg, overshoots, tr.at_turn("run", limit), tr)


@dataclass
class Stopping:
    speed_kn: float
    track_reach_m: float  # distance run along the track until dead in the water
    head_reach_m: float  # advance along the approach course
    time_s: float
    track: Track


def stopping(vt: VesselType, speed_kn: float) -> Stopping:
    """Speed command 0 (the speed loop goes full astern), rudder amidships, until the surge speed reaches zero."""
    tr = _simulate(vt, speed_kn, lambda _: (0.0, 0.0), lambda tr: tr.u[-1] <= 0.0)
    u = tr.array("u")
    f = u[-2] / (u[-2] - u[-1]) if len(u) > 1 and u[-1] <= 0.0 else 1.0

    def at_stop(name):
        vals = getattr(tr, name)
        return vals[-2] + f * (vals[-1] - vals[-2])

    return Stopping(speed_kn, at_stop("run"), at_stop("y"), at_stop("t"), tr)


# --- report ----------------------------------------------------------------------------------------------------------


@dataclass
class Criterion:
    trial: str
    speed_kn: float
    quantity: str
    value: float
    unit: str  # "m" (also reported in ship lengths) or "deg"
    limit: float | None  # IMO MSC.137(76) limit, in ship lengths for "m", in degrees for "deg"; None: no criterion
    length_m: float

    @property
    def in_lengths(self) -> float | None:
        return self.value / self.length_m if self.unit == "m" else None

    @property
    def meets(self) -> bool | None:
        if self.limit is None:
            return None
        return bool((self.in_lengths if self.unit == "m" else self.value) <= self.limit)

    def as_dict(self) -> dict:
        d = {
            "trial": self.trial,
            "speed_kn": self.speed_kn,
            "quantity": self.quantity,
            "value": float(self.value),
            "unit": self.unit,
            "imo_limit": self.limit,
            "imo_limit_unit": "L" if self.unit == "m" else "deg",
            "meets_imo": self.meets,
        }
        if self.unit == "m":
            d["value_L"] = float(self.in_lengths)
        return d


def _overshoot_limits(length_m: float, speed_ms: float) -> tuple[float, float]:
    """First and second overshoot limits of the 10°/10° zig-zag (MSC.137(76) 5.3.3.1-2), from L/V in seconds."""
    lv = length_m / speed_ms
    if lv < 10.0:
        return 10.0, 25.0
    if lv >= 30.0:
        return 20.0, 40.0
    return 5.0 + 0.5 * lv, 17.5 + 0.75 * lv


@dataclass
class TrialReport:
    vessel: str
    length_m: float
    turning: list[TurningCircle]
    zigzags: list[ZigZag]
    stops: list[Stopping]

    def criteria(self) -> list[Criterion]:
        L = self.length_m
        out = []
        for tc in self.turning:
            name = f"turning circle {tc.rudder_deg:g}°"
            out += [
                Criterion(name, tc.speed_kn, "advance", tc.advance_m, "m", 4.5, L),
                Criterion(name, tc.speed_kn, "tactical diameter", tc.tactical_diameter_m, "m", 5.0, L),
                Criterion(name, tc.speed_kn, "transfer", tc.transfer_m, "m", None, L),
                Criterion(name, tc.speed_kn, "steady turning radius", tc.steady_radius_m, "m", None, L),
            ]
        for zz in self.zigzags:
            name = f"zig-zag {zz.angle_deg:g}°/{zz.angle_deg:g}°"
            if zz.angle_deg == 10.0:
                first, second = _overshoot_limits(L, kn_to_ms(zz.speed_kn))
                out += [
                    Criterion(
                        "initial turning 10°",
                        zz.speed_kn,
                        "run to 10° heading change",
                        zz.initial_turn_run_m,
                        "m",
                        2.5,
                        L,
                    ),
                    Criterion(name, zz.speed_kn, "first overshoot", zz.overshoots_deg[0], "deg", first, L),
                    Criterion(name, zz.speed_kn, "second overshoot", zz.overshoots_deg[1], "deg", second, L),
                ]
            else:
                out.append(
                    Criterion(
                        name,
                        zz.speed_kn,
                        "first overshoot",
                        zz.overshoots_deg[0],
                        "deg",
                        25.0 if zz.angle_deg == 20.0 else None,
                        L,
                    )
                )
        for st in self.stops:
            out += [
                Criterion("stopping (full astern)", st.speed_kn, "track reach", st.track_reach_m, "m", 15.0, L),
                Criterion("stopping (full astern)", st.speed_kn, "head reach", st.head_reach_m, "m", None, L),
            ]
        return out

    def as_dict(self) -> dict:
        return {
            "vessel": self.vessel,
            "length_m": self.length_m,
            "reference": "IMO MSC.137(76) 5.3",
            "results": [c.as_dict() for c in self.criteria()],
            "steady_turn": [
                {"speed_kn": tc.speed_kn, "steady_speed_kn": tc.steady_speed_kn, "steady_radius_m": tc.steady_radius_m}
                for tc in self.turning
            ],
            "stopping_time_s": {f"{st.speed_kn:g}": float(st.time_s) for st in self.stops},
        }

    def table(self) -> str:
        rows = [("trial", "approach", "quantity", "value", "in L", "IMO limit", "meets")]
        for c in self.criteria():
            value = f"{c.value:.1f} m" if c.unit == "m" else f"{c.value:.1f}°"
            lengths = f"{c.in_lengths:.2f} L" if c.unit == "m" else ""
            if c.limit is None:
                limit, meets = "-", ""
            else:
                limit = f"≤ {c.limit:g} L" if c.unit == "m" else f"≤ {c.limit:g}°"
                meets = "yes" if c.meets else "no"
            rows.append((c.trial, f"{c.speed_kn:g} kn", c.quantity, value, lengths, limit, meets))
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        head = (
            f"{self.vessel}: L = {self.length_m:g} m. Limits: IMO MSC.137(76), written for ships of 100 m and "
            f"over; a reference here."
        )
        return "\n".join([head, "", *lines])


def run_trials(vt: VesselType, speeds_kn: tuple[float, ...] = SPEEDS_KN) -> TrialReport:
    return TrialReport(
        vessel=vt.name,
        length_m=vt.length_m,
        turning=[turning_circle(vt, s) for s in speeds_kn],
        zigzags=[zigzag(vt, s, a) for a in (10.0, 20.0) for s in speeds_kn],
        stops=[stopping(vt, s) for s in speeds_kn],
    )


def plot_trials(report: TrialReport, path) -> None:
    """Turning circles, zig-zags and stopping tracks in one figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L = report.length_m
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    ax = axes[0, 0]
    for tc in report.turning:
        ax.plot(tc.track.array("x") / L, tc.track.array("y") / L, label=f"{tc.speed_kn:g} kn")
    ax.set(
        title=f"Turning circle, {report.turning[0].rudder_deg:g}° starboard",
        xlabel="transfer (x east) / L",
        ylabel="advance (y north) / L",
        aspect="equal",
    )
    ax.grid(True, alpha=0.3)
    ax.legend()
    for ax, angle in ((axes[0, 1], 10.0), (axes[1, 0], 20.0)):
        for zz in (z for z in report.zigzags if z.angle_deg == angle):
            t = zz.track.array("t")
            (line,) = ax.plot(t, np.degrees(zz.track.array("turn")), label=f"heading change, {zz.speed_kn:g} kn")
            ax.plot(
                t,
                np.degrees(zz.track.array("delta")),
                "--",
                color=line.get_color(),
                alpha=0.6,
                label=f"rudder, {zz.speed_kn:g} kn",
            )
        ax.set(title=f"Zig-zag {angle:g}°/{angle:g}°", xlabel="time (s)", ylabel="deg")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[1, 1]
    for st in report.stops:
        ax.plot(st.track.array("run") / L, ms_to_kn(st.track.array("u")), label=f"from {st.speed_kn:g} kn")
    ax.set(title="Stopping (speed command 0: full astern)", xlabel="distance run / L", ylabel="surge speed (kn)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.suptitle(f"{report.vessel}: manoeuvring trials (marine-marl vessel trial {report.vessel})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
