"""marine-marl: multi-agent collision avoidance of unmanned surface vehicles in restricted waters."""

__version__ = "0.1.0"


def load_scenario(path):
    """Read and validate a scenario file (see docs/scenarios.md)."""
    from marine_marl.scenario import load_scenario as _load

    return _load(path)


def parallel_env(scenario, render_mode=None, controllers=None, **overrides):
    """A PettingZoo ParallelEnv of a scenario (a Scenario or a path); ``controllers`` ship id -> controller overrides
    (``external``: the caller drives it); ``overrides`` are EnvConfig fields."""
    from marine_marl.env import parallel_env as _make

    return _make(scenario, render_mode=render_mode, controllers=controllers, **overrides)


def _register() -> None:
    """``gymnasium.make("marine_marl/MarineGym-v0", scenario=PATH, ...)``: the single-agent view (``MarineGymEnv``)."""
    import gymnasium

    if "marine_marl/MarineGym-v0" not in gymnasium.registry:
        gymnasium.register(id="marine_marl/MarineGym-v0", entry_point="marine_marl.env.gym:MarineGymEnv")


_register()
