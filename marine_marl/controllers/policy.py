"""``policy:PATH``: a trained checkpoint driving ships, its recurrent state carried from step to step. The World
applies §3.3.2's speed rule and the transit autopilot (``EnvConfig.transit_autopilot``) to its commands."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from marine_marl.controllers.base import Controller, ShipView
from marine_marl.layout import Layout, check_layout
from marine_marl.learning.checkpoint import Policy, load_checkpoint


class PolicyController(Controller):
    """The checkpoint's deterministic action for every ship it drives; a checkpoint trained on another observation
    layout is refused when loaded (``Layout`` check). ``layout_for(name)`` is the environment's layout of the kind
    the checkpoint names (with radar contacts or without); the view's observation may be wider, its leading columns
    being that layout's."""

    name = "policy"
    learned = True

    def __init__(self, path, layout_for: Callable[[str], Layout]):
        self.path = str(path)
        ck = load_checkpoint(path)
        check_layout(ck["layout"], layout_for(ck["layout"].name), self.path)
        self.policy = Policy.of(ck, path)

    @property
    def contacts(self) -> bool:
        return self.policy.contacts

    def reset(self, shape: tuple[int, int], envs: np.ndarray) -> None:
        self.policy.reset(np.repeat(envs, shape[1]))  # one row of state per ship, env-major

    def act(self, view: ShipView) -> np.ndarray:
        B, N, _ = view.observation.shape
        n = self.policy.layout.obs_dim
        return self.policy.act(view.observation[..., :n].reshape(B * N, n)).reshape(B, N, -1)
