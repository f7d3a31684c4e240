"""DDPG, the paper's off-policy baseline (§4.2, Table 7): deterministic MLP actor, MLP critic Q(s, a), a replay buffer,
target networks updated softly, Gaussian exploration noise. Same VecEnv interface and learner shape as ``ppo.PPO``.

Reads top to bottom: hyperparameters, networks, replay buffer, the learner (collect n_steps, then a fixed number of
gradient updates).
"""

from __future__ import annotations

import copy

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field
from torch import nn

from marine_marl.layout import radar_dims
from marine_marl.learning.ppo import ObsNorm, RewardScaler, mlp
from marine_marl.learning.vec_env import EpisodeLog, VecEnv, unit_to_box


class DDPGConfig(BaseModel):
    """DDPG's hyperparameters; the ``learner`` section of a training config."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    hidden_sizes: tuple[int, ...] = Field((256, 256), description="Hidden layers of the actor and of the critic MLPs.")
    gamma: float = Field(0.96, ge=0.0, le=1.0, description="Discount (Table 2), as for PPO.")
    near_field_nm: float | None = Field(
        0.5, gt=0.0, description="Radar lengths also enter as exp(-d / this), nm, as for PPO; None: linear only."
    )
    actor_lr: float = Field(3e-4, gt=0.0, description="Adam's learning rate of the actor (Table 2's learning rate).")
    critic_lr: float = Field(3e-4, gt=0.0, description="Adam's learning rate of the critic.")
    tau: float = Field(
        0.005, gt=0.0, le=1.0, description="Soft update of the target networks: p_target <- (1 - tau) p_target + tau p."
    )
    noise: float = Field(
        0.1, ge=0.0, description="Exploration noise std in [-1, 1] action units (2.5 deg rudder, 1 kn speed)."
    )
    buffer_size: int = Field(300_000, ge=1, description="Replay buffer, transitions (about 100 MB at 42 observations).")
    batch_size: int = Field(256, ge=1, description="Transitions per gradient update.")
    learning_starts: int = Field(
        10_000, ge=0, description="Env steps of uniform random actions before the actor acts and learns."
    )
    n_steps: int = Field(4, ge=1, description="Vector steps per iteration: 4 x 256 envs = 1,024 transitions.")
    updates_per_iteration: int = Field(
        16,
        ge=1,
        description="Gradient updates per iteration: 16 x 256 samples, each transition replayed about 4 times.",
    )
    threads: int = Field(
        2,
        ge=1,
        description="torch.set_num_threads. The env's kernels take numba's threads (NUMBA_NUM_THREADS, every core by "
        "default): two runs side by side on two cores want 1 here and NUMBA_NUM_THREADS=1 each, or their threads "
        'wait on each other (docs/experiments.md, "Every ship learning").',
    )


class Actor(nn.Module):
    """Normalised observation -> MLP -> tanh: an action in [-1, 1] units."""

    def __init__(self, obs_low, obs_high, act_dim: int, cfg: DDPGConfig, n_radar: int = 0):
        super().__init__()
        self.norm = ObsNorm(obs_low, obs_high, n_radar, cfg.near_field_nm)
        self.net = mlp([self.norm.out_dim, *cfg.hidden_sizes, act_dim], nn.ReLU, out_gain=0.01)

    def forward(self, obs):
        return torch.tanh(self.net(self.norm(obs)))

    def initial_state(self, n: int):
        return torch.zeros(n, 0)

    def mean_action(self, obs, state):
        return self(obs), state


class Critic(nn.Module):
    def __init__(self, obs_low, obs_high, act_dim: int, cfg: DDPGConfig, n_radar: int = 0):
        super().__init__()
        self.norm = ObsNorm(obs_low, obs_high, n_radar, cfg.near_field_nm)
        self.net = mlp([self.norm.out_dim + act_dim, *cfg.hidden_sizes, 1], nn.ReLU)

    def forward(self, obs, u):
        return self.net(torch.cat([self.norm(obs), u], -1)).squeeze(-1)


class ReplayBuffer:
    """A ring of transitions (obs, action in [-1, 1] units, raw reward, next obs, terminated)."""

    def __init__(self, size: int, obs_dim: int, act_dim: int):
        self.obs = np.zeros((size, obs_dim), np.float32)
        self.next_obs = np.zeros((size, obs_dim), np.float32)
        self.actions = np.zeros((size, act_dim), np.float32)
        self.rewards = np.zeros(size, np.float32)
        self.terminated = np.zeros(size, np.float32)
        self.capacity, self.pos, self.size = size, 0, 0

    def add(self, obs, actions, rewards, next_obs, terminated) -> None:
        at = (self.pos + np.arange(len(obs))) % self.capacity
        self.obs[at], self.actions[at], self.rewards[at] = obs, actions, rewards
        self.next_obs[at], self.terminated[at] = next_obs, terminated
        self.pos = (self.pos + len(obs)) % self.capacity
        self.size = min(self.size + len(obs), self.capacity)

    def sample(self, n: int, rng: np.random.Generator):
        i = rng.integers(0, self.size, n)
        return tuple(
            torch.from_numpy(a[i]) for a in (self.obs, self.actions, self.rewards, self.next_obs, self.terminated)
        )


class DDPG:
    """The learner: ``start`` the environments, then ``iterate`` (collect n_steps, update) as often as wanted."""

    def __init__(self, env: VecEnv, cfg: DDPGConfig, seed: int):
        torch.set_num_threads(cfg.threads)
        torch.manual_seed(seed)
        self.rng = np.random.default_rng(seed)
        self.env, self.cfg = env, cfg
        args = (env.obs_low, env.obs_high, env.act_dim, cfg, radar_dims(env.layout))
        self.net, self.critic = Actor(*args), Critic(*args)
        self.net_target, self.critic_target = copy.deepcopy(self.net), copy.deepcopy(self.critic)
        self.actor_opt = torch.optim.Adam(self.net.parameters(), lr=cfg.actor_lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg.critic_lr)
        self.buffer = ReplayBuffer(cfg.buffer_size, env.obs_dim, env.act_dim)
        self.rewards = RewardScaler(env.n_envs, cfg.gamma)
        self.episodes = EpisodeLog()
        self.iteration = self.env_steps = 0

    def start(self, seed: int) -> None:
        self.obs = np.array(self.env.reset(seed), np.float32)
        self.rewards.ret[:] = 0.0

    def collect(self) -> None:
        env, cfg = self.env, self.cfg
        for _ in range(cfg.n_steps):
            if self.env_steps < cfg.learning_starts:
                u = self.rng.uniform(-1.0, 1.0, (env.n_envs, env.act_dim)).astype(np.float32)
            else:
                with torch.no_grad():
                    u = self.net(torch.from_numpy(self.obs)).numpy()
                u = np.clip(u + cfg.noise * self.rng.standard_normal(u.shape), -1.0, 1.0).astype(np.float32)
            obs, reward, term, trunc, restarted, info = env.step(unit_to_box(u, env.act_low, env.act_high))
            obs = np.array(obs, np.float32)
            # obs after a truncation is the terminal observation: bootstrap on it. A restart step is no transition.
            keep = ~restarted
            self.buffer.add(self.obs[keep], u[keep], reward[keep], obs[keep], term[keep])
            self.rewards.observe(np.asarray(reward, np.float64), term | trunc, keep)
            self.episodes.add(info)
            self.obs = obs
            self.env_steps += env.n_envs

    def update(self) -> dict:
        cfg = self.cfg
        sums = dict.fromkeys(("actor_loss", "critic_loss", "q_mean"), float("nan"))
        if self.env_steps >= cfg.learning_starts and self.buffer.size >= cfg.batch_size:
            sums = dict.fromkeys(sums, 0.0)
            scale = 1.0 / self.rewards.std  # the running std of the discounted return, as for PPO
            for _ in range(cfg.updates_per_iteration):
                obs, u, reward, next_obs, term = self.buffer.sample(cfg.batch_size, self.rng)
                with torch.no_grad():
                    target = reward * scale + cfg.gamma * (1 - term) * self.critic_target(
                        next_obs, self.net_target(next_obs)
                    )
                q = self.critic(obs, u)
                critic_loss = ((q - target) ** 2).mean()
                self.critic_opt.zero_grad()
                critic_loss.backward()
                self.critic_opt.step()
                actor_loss = -self.critic(obs, self.net(obs)).mean()
                self.actor_opt.zero_grad()
                actor_loss.backward()
                self.actor_opt.step()
                with torch.no_grad():
                    for net, target_net in ((self.net, self.net_target), (self.critic, self.critic_target)):
                        for p, pt in zip(net.parameters(), target_net.parameters()):
                            pt.lerp_(p, cfg.tau)
                sums["actor_loss"] += actor_loss.item()
                sums["critic_loss"] += critic_loss.item()
                sums["q_mean"] += q.mean().item()
            sums = {k: v / cfg.updates_per_iteration for k, v in sums.items()}
        self.iteration += 1
        return sums

    def iterate(self) -> dict:
        self.collect()
        losses = self.update()
        return {**self.episodes.summary(), **losses}

    def train_state(self) -> dict:
        """Everything but the actor's weights (the checkpoint's ``weights``) and the replay buffer, which resuming
        refills."""
        return {
            "iteration": self.iteration,
            "env_steps": self.env_steps,
            "critic": self.critic.state_dict(),
            "actor_target": self.net_target.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "reward_scaler": self.rewards.state_dict(),
            "torch_rng": torch.get_rng_state(),
            "numpy_rng": self.rng.bit_generator.state,
        }

    def load_train_state(self, s: dict) -> None:
        self.iteration, self.env_steps = s["iteration"], s["env_steps"]
        self.critic.load_state_dict(s["critic"])
        self.net_target.load_state_dict(s["actor_target"])
        self.critic_target.load_state_dict(s["critic_target"])
        self.actor_opt.load_state_dict(s["actor_opt"])
        self.critic_opt.load_state_dict(s["critic_opt"])
        self.rewards.load_state_dict(s["reward_scaler"])
        torch.set_rng_state(s["torch_rng"])
        self.rng.bit_generator.state = s["numpy_rng"]
