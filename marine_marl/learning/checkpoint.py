"""Checkpoints: one file holding the algorithm, its config, the observation/action layout it was trained on, the weights
of the acting network and (for resuming) the training state. And ``Policy``, the deterministic actor loaded from one.

A checkpoint is written atomically (a temporary file in the same folder, then ``os.replace``), so a reader never sees
half a file and a crash while saving keeps the previous checkpoint. It carries a SHA-256 of its weights
(``weights_sha256``), checked on loading, so a corrupted file is refused rather than acting differently. Loading
unpickles tensors and plain data only (``weights_only``): a crafted file cannot run code.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import re
import tempfile
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np
import torch
from pydantic import BaseModel, ValidationError

from marine_marl.errors import InputError
from marine_marl.layout import Layout, check_layout, has_contacts, radar_dims
from marine_marl.learning.ddpg import Actor, DDPGConfig
from marine_marl.learning.ppo import ActorCritic, PPOConfig
from marine_marl.learning.vec_env import unit_to_box

FORMAT = "marine_marl.checkpoint.v1"
PPO_ALGOS = {"ppo-gru": "gru", "ppo-lstm": "lstm", "ppo-mlp": "mlp"}  # algorithm -> PPO torso
ALGOS = (*PPO_ALGOS, "ddpg")


def weights_hash(weights: dict) -> str:
    """SHA-256 over each tensor's name, dtype, shape and bytes, in sorted name order."""
    h = hashlib.sha256()
    for name in sorted(weights):
        t = weights[name].detach().cpu().contiguous()
        h.update(f"{name}\0{t.dtype}\0{tuple(t.shape)}\0".encode())
        h.update(t.reshape(-1).view(torch.uint8).numpy().tobytes())  # bytes whatever the dtype (bfloat16 too)
    return h.hexdigest()


def save_checkpoint(path, algo: str, config: dict, layout: Layout, weights: dict, train_state: dict | None = None):
    path = Path(path)
    payload = {
        "format": FORMAT,
        "algo": algo,
        "config": config,
        "layout": asdict(layout),
        "weights": weights,
        "weights_sha256": weights_hash(weights),
        "train_state": train_state,
    }
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(payload, f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a checkpoint is an ordinary file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_checkpoint(path, expect: Layout | None = None) -> dict:
    """The checkpoint's contents (``layout`` as a Layout); InputError when it is missing, unreadable, holds anything
    but tensors and plain data, is malformed (the key named: a missing ``algo``, a ``config`` or ``weights`` that is
    no mapping, a ``layout`` key missing, extra or of the wrong type), has weights that do not match their stored
    hash, or does not fit ``expect``.
    A checkpoint without a hash (written before checkpoints carried one) loads unchecked."""
    path = Path(path)
    if not path.is_file():
        raise InputError("checkpoint not found", file=str(path))
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as e:  # torch's own message advises weights_only=False, which would run the code
        found = re.search(r"WeightsUnpickler error:\s*(.+?)(?: was not an allowed|\n|$)", str(e))
        raise InputError(
            f"not a readable checkpoint: it holds something other than tensors and plain data"
            f"{f' ({found[1]})' if found else ''}, which is never unpickled as it could run code",
            file=str(path),
        ) from None
    except Exception as e:  # torch raises many kinds for a file that is not a checkpoint
        raise InputError(
            f"not a readable checkpoint ({type(e).__name__}: {(str(e).splitlines() or [''])[0][:200]})", file=str(path)
        ) from None
    if not isinstance(ck, dict) or ck.get("format") != FORMAT:
        found = ck.get("format") if isinstance(ck, dict) else type(ck).__name__
        raise InputError(
            f"not a marine-marl checkpoint (format {found!r}, expected {FORMAT!r})", file=str(path), key="format"
        )
    if "algo" not in ck:
        raise InputError("missing: the algorithm that trained it", file=str(path), key="algo")
    if ck["algo"] not in ALGOS:
        raise InputError(f"unknown algorithm {ck['algo']!r}; known: {', '.join(ALGOS)}", file=str(path), key="algo")
    if not isinstance(ck.get("config"), dict) or not all(isinstance(k, str) for k in ck["config"]):
        raise InputError(
            f"the config must be a mapping of settings, got {type(ck.get('config')).__name__}",
            file=str(path),
            key="config",
        )
    if ck.setdefault("train_state", None) is not None and not isinstance(ck["train_state"], dict):
        raise InputError("the training state must be a mapping", file=str(path), key="train_state")
    weights = ck.get("weights")
    if not isinstance(weights, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) and v.layout == torch.strided for k, v in weights.items()
    ):
        raise InputError("the weights must be a mapping of names to dense tensors", file=str(path), key="weights")
    if "weights_sha256" in ck and ck["weights_sha256"] != weights_hash(weights):
        raise InputError("weights do not match their stored hash: the file is corrupted", file=str(path), key="weights")
    ck["layout"] = _layout(ck.get("layout"), str(path))
    if expect is not None:
        check_layout(ck["layout"], expect, str(path))
    return ck


def _number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _layout(saved, file: str) -> Layout:
    """The Layout a checkpoint stores (``asdict``); InputError at ``layout.<key>`` for a missing or extra key or a
    value of the wrong type or length."""
    names = [f.name for f in fields(Layout)]
    if not isinstance(saved, dict):
        raise InputError(f"must be a mapping of {', '.join(names)}, got {type(saved).__name__}", file, key="layout")
    for key in names:
        if key not in saved:
            raise InputError("missing", file, key=f"layout.{key}")
    extra = sorted(map(str, set(saved) - set(names)))
    if extra:
        raise InputError(f"unknown key; known: {', '.join(names)}", file, key=f"layout.{extra[0]}")
    if not isinstance(saved["name"], str):
        raise InputError(f"must be a layout id (text), got {saved['name']!r}", file, key="layout.name")
    for key in ("obs_dim", "act_dim"):
        if not isinstance(saved[key], int) or isinstance(saved[key], bool) or saved[key] < 1:
            raise InputError(f"must be a positive integer, got {saved[key]!r}", file, key=f"layout.{key}")
    for key, dim in (("obs_low", "obs_dim"), ("obs_high", "obs_dim"), ("act_low", "act_dim"), ("act_high", "act_dim")):
        v = saved[key]
        if not isinstance(v, list | tuple) or len(v) != saved[dim] or not all(map(_number, v)):
            raise InputError(f"must be {dim} = {saved[dim]} numbers", file, key=f"layout.{key}")
    return Layout(**{k: tuple(v) if isinstance(v, list) else v for k, v in saved.items()})


def make_config(algo: str, overrides: dict | None):
    """The algorithm's config (``PPOConfig`` or ``DDPGConfig``) with ``overrides``; InputError at the setting's key
    for an unknown setting, a bad value or a torso the name contradicts."""
    if algo not in ALGOS:
        raise InputError(f"unknown algorithm {algo!r}; use one of {', '.join(ALGOS)}", key="algo")
    if overrides is not None and not isinstance(overrides, dict):
        raise InputError(f"the {algo} settings must be a mapping, got {overrides!r}")
    cls = DDPGConfig if algo == "ddpg" else PPOConfig
    overrides = dict(overrides or {})
    if algo in PPO_ALGOS:
        torso = overrides.setdefault("torso", PPO_ALGOS[algo])
        if torso != PPO_ALGOS[algo]:
            raise InputError(f"{algo} has a {PPO_ALGOS[algo]} torso, not {torso!r}", key="torso")
    try:
        return cls.model_validate(overrides)
    except ValidationError as e:
        raise located(e, cls) from None


def located(e: ValidationError, model: type[BaseModel], file=None, prefix: str | None = None) -> InputError:
    """The first problem of ``model``'s ValidationError ``e`` as an InputError at its key path (``head_sizes[0]``,
    after ``prefix.``); an unknown key lists the keys known there."""
    err = e.errors()[0]
    loc, key, problem = err["loc"], prefix or "", err["msg"]
    for part in loc:
        key += f"[{part}]" if isinstance(part, int) else f".{part}" if key else str(part)
    if err["type"] == "extra_forbidden":
        for part in loc[:-1]:  # down to the model the key is in, where it is one
            field = model.model_fields.get(part) if _is_model(model) else None
            model = field.annotation if field is not None else None
        known = f"; known: {', '.join(model.model_fields)}" if _is_model(model) else ""
        problem = f"unknown setting {loc[-1]!r}{known}"
    elif err["type"] == "value_error":
        problem = str(err["ctx"]["error"])
    else:
        problem += f" (got {err['input']!r})"
    return InputError(problem, file=None if file is None else str(file), key=key or None)


def _is_model(cls) -> bool:
    return isinstance(cls, type) and issubclass(cls, BaseModel)


# Settings that every recipe left at these values, since removed; older checkpoints still carry them.
RETIRED_SETTINGS = {"norm_adv": True, "norm_reward": True, "ent_coef": 0.0}


def saved_config(ck: dict, file):
    """The config a loaded checkpoint was trained with; InputError naming ``file`` and ``config.<setting>`` for a
    setting this version does not know (a checkpoint written by another version)."""
    config = {k: v for k, v in ck["config"].items() if not (k in RETIRED_SETTINGS and v == RETIRED_SETTINGS[k])}
    try:
        return make_config(ck["algo"], config)
    except InputError as e:
        raise InputError(
            f"{e.problem} (written by another version of marine-marl? retrain it)",
            file=str(file),
            key=f"config.{e.key}",
        ) from None


def build_net(algo: str, cfg, layout: Layout) -> torch.nn.Module:
    """The acting network of ``algo`` for ``layout`` and its config ``cfg``, untrained."""
    if algo == "ddpg":
        return Actor(layout.obs_low, layout.obs_high, layout.act_dim, cfg, radar_dims(layout.name))
    return ActorCritic(layout.obs_low, layout.obs_high, layout.act_dim, cfg, radar_dims(layout.name))


def load_weights(net: torch.nn.Module, weights: dict, file) -> None:
    """Load a checkpoint's weights into ``net``; InputError when their names or shapes differ (a checkpoint written
    by a version whose network the config no longer describes, e.g. before the near-field radar inputs)."""
    try:
        net.load_state_dict(weights)
    except RuntimeError as e:
        detail = " ".join(str(e).split())[:300]
        raise InputError(
            f"the weights do not fit the network its config describes (written by another version of "
            f"marine-marl? retrain it): {detail}",
            file=str(file),
            key="weights",
        ) from None


class Policy:
    """Deterministic actions (the Gaussian's mean; DDPG's actor) for a batch of observations (B, obs_dim), in the
    env's action box. A recurrent state is carried across calls; ``reset(mask)`` forgets it where episodes start.
    A batch of a new size starts from a fresh state."""

    def __init__(self, net: torch.nn.Module, layout: Layout, algo: str):
        self.net, self.layout, self.algo = net.eval(), layout, algo
        self.act_low = np.asarray(layout.act_low, np.float32)
        self.act_high = np.asarray(layout.act_high, np.float32)
        self.state = None

    @classmethod
    def load(cls, path, expect: Layout | None = None) -> Policy:
        return cls.of(load_checkpoint(path, expect), path)

    @classmethod
    def of(cls, ck: dict, path) -> Policy:
        """The policy of a checkpoint already loaded (``load_checkpoint``) from ``path``."""
        net = build_net(ck["algo"], saved_config(ck, path), ck["layout"])
        load_weights(net, ck["weights"], path)
        return cls(net, ck["layout"], ck["algo"])

    @property
    def contacts(self) -> bool:
        """Whether the policy sees the radar contacts: feed it ``World.observations(policy.contacts)``."""
        return has_contacts(self.layout.name)

    def reset(self, mask=None) -> None:
        """Episode starts: the carried state of the environments where ``mask`` (B,) is True (all when None) becomes
        the network's initial state."""
        if self.state is not None:
            rows = slice(None) if mask is None else torch.as_tensor(np.asarray(mask, bool))
            self.state[rows] = self.net.initial_state(1)

    def act(self, obs) -> np.ndarray:
        return unit_to_box(self.mean(obs), self.act_low, self.act_high)

    def mean(self, obs) -> np.ndarray:
        """The action in the network's [-1, 1] units before clipping (B, act_dim); advances the carried state."""
        obs = torch.as_tensor(np.asarray(obs, np.float32))
        if obs.ndim != 2 or obs.shape[1] != self.layout.obs_dim:
            raise InputError(f"policy takes observations of shape (B, {self.layout.obs_dim}), got {tuple(obs.shape)}")
        if self.state is None or len(self.state) != len(obs):
            self.state = self.net.initial_state(len(obs))
        with torch.no_grad():
            u, self.state = self.net.mean_action(obs, self.state)
        return u.numpy()
