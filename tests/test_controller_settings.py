"""Scripted controllers take their settings from a scenario file: ``controller: {name: dwa, horizon_s: 90, ...}``."""

import pytest
import yaml
from scenario_text import GOOD
from scenario_text import load as load_text

from marine_marl.cli.config import show_text
from marine_marl.controllers import SCRIPTED, controller_kwargs, settings_models
from marine_marl.env import World
from marine_marl.errors import ScenarioError


def load(controller: str):
    """GOOD with the own ship's controller on its line 8, and a dwa TS with its defaults."""
    own = GOOD.replace("    speed_kn: 14.0", f"    speed_kn: 14.0\n    controller: {controller}")
    return load_text(own.replace("    speed_kn: 7.0", "    speed_kn: 7.0\n    controller: dwa"))


def test_a_scripted_controller_takes_its_settings_from_the_scenario():
    w = World([load("{name: dwa, horizon_s: 90, land: {half_width_nm: 0.3}, autopilot: {lambda_: 0.7}}")])
    (own, own_mask), (plain, plain_mask) = sorted(w.controllers, key=lambda c: c[1][0, 1])
    assert own is not plain  # the same name with other settings: a controller of its own
    assert own_mask[0].tolist() == [True, False]
    assert own.cfg.horizon_s == 90.0
    assert own.cfg.land.half_width_nm == 0.3
    assert own.autopilot.cfg.lambda_ == 0.7
    assert plain.cfg.horizon_s == 120.0  # the defaults
    assert plain.autopilot.cfg.lambda_ == 0.5


@pytest.mark.parametrize(
    "controller, key, words",
    [
        ("{name: dwa, horizon_s: -5}", "ships[0].controller.horizon_s", "greater than 0"),
        ("{name: dwa, autopilot: {lambda_: 3}}", "ships[0].controller.autopilot.lambda_", "less than or equal"),
        ("{name: dwa, horizon: 90}", "ships[0].controller.horizon", "horizon_s"),
        ("{name: colreg}", "ships[0].controller", "unknown controller 'colreg'"),
        ("{horizon_s: 90}", "ships[0].controller", "with a name"),
        ("{name: external, horizon_s: 90}", "ships[0].controller", "takes no settings"),
    ],
)
def test_a_bad_setting_is_a_located_error(controller, key, words):
    with pytest.raises(ScenarioError) as e:
        load(controller)
    (err,) = e.value.errors
    assert err.key == key
    assert words in err.problem
    assert err.line == 8  # the line of the os ship's controller


@pytest.mark.parametrize("name", list(SCRIPTED))
def test_config_show_prints_a_controllers_settings_as_its_defaults(name):
    doc = yaml.safe_load(show_text(controller=name))["controller"]
    assert doc.pop("name") == name
    kwargs = controller_kwargs(name, doc)
    assert {p: m().model_dump() for p, m in settings_models(name)} == {p: c.model_dump() for p, c in kwargs.items()}


@pytest.mark.parametrize("name", list(SCRIPTED))
def test_a_controllers_own_fields_and_its_other_configs_have_distinct_names(name):
    (_, own), *others = settings_models(name)
    assert not set(own.model_fields) & {p for p, _ in others}
