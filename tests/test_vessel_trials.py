"""Manoeuvring trials and the vessel/bench commands: geometry and symmetry of the results, not snapshots."""

import json
import math

import pytest
from click.testing import CliRunner

from marine_marl.cli.bench import bench
from marine_marl.cli.vessel import vessel
from marine_marl.errors import InputError
from marine_marl.evaluation.bench import run_benchmarks
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.trials import _overshoot_limits, run_trials, turning_circle

VT = load_vessel_type("usv7m")


@pytest.fixture(scope="module")
def report():
    return run_trials(VT)


def test_turning_circle_geometry(report):
    for tc in report.turning:
        assert 0 < tc.transfer_m < tc.tactical_diameter_m
        assert 0 < tc.advance_m
        assert 0 < tc.steady_radius_m < tc.tactical_diameter_m
        assert tc.steady_speed_kn < tc.speed_kn  # a hard turn costs speed


def test_port_turn_mirrors_starboard():
    stbd, port = turning_circle(VT, 14.0), turning_circle(VT, 14.0, -VT.max_rudder_deg)
    for name in ("advance_m", "transfer_m", "tactical_diameter_m", "steady_radius_m"):
        assert getattr(port, name) == pytest.approx(getattr(stbd, name), abs=1e-9)


def test_zigzag_and_stopping_trends(report):
    first = {(z.speed_kn, z.angle_deg): z.overshoots_deg[0] for z in report.zigzags}
    for s in (14.0, 20.0):
        assert 0 < first[(s, 10.0)] < first[(s, 20.0)]
    for z in report.zigzags:
        assert all(o > 0 for o in z.overshoots_deg)
        assert len(z.overshoots_deg) == 4
    reach = {st.speed_kn: st.track_reach_m for st in report.stops}
    assert 0 < reach[14.0] < reach[20.0]


def test_overshoot_limits_follow_msc_137():
    assert _overshoot_limits(7.0, 7.0) == (10.0, 25.0)  # L/V < 10 s
    assert _overshoot_limits(200.0, 10.0) == pytest.approx((15.0, 32.5))  # L/V = 20 s
    assert _overshoot_limits(300.0, 10.0) == (20.0, 40.0)


def test_usv7m_meets_the_imo_reference(report):
    """docs/model.md states that usv7m meets every MSC.137(76) criterion it is measured against."""
    judged = [c for c in report.criteria() if c.limit is not None]
    assert len(judged) == 14
    assert all(c.meets for c in judged)


def test_trial_command_prints_table_json_and_plot(tmp_path):
    runner = CliRunner()
    result = runner.invoke(vessel, ["trial", "usv7m"])
    assert result.exit_code == 0, result.output
    assert "tactical diameter" in result.output
    assert "MSC.137(76)" in result.output
    png = tmp_path / "trials.png"
    result = runner.invoke(vessel, ["trial", "usv7m", "--json", "--plot", str(png)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    td = [r for r in data["results"] if r["quantity"] == "tactical diameter"]
    assert {r["speed_kn"] for r in td} == {14.0, 20.0}
    assert all(r["value_L"] == pytest.approx(r["value"] / 7.0) for r in td)
    assert png.stat().st_size > 10_000


def test_trial_command_unknown_type():
    result = CliRunner().invoke(vessel, ["trial", "nosuchboat"])
    assert isinstance(result.exception, InputError)
    assert "usv7m" in str(result.exception)


def test_bench_reports_dynamics_throughput():
    rows = run_benchmarks(["dynamics"], min_time_s=0.02)
    assert [r["ships"] for r in rows] == [1, 1024, 1024]
    assert all(r["ship_substeps_per_s"] > 0 and math.isfinite(r["us_per_ship_per_decision_step"]) for r in rows)
    result = CliRunner().invoke(bench, ["--json", "--seconds", "0.02", "--only", "dynamics"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)[1]["benchmark"] == "dynamics"
