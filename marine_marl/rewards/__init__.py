"""Rewards (Eq. 18-23): each term separately and their sum, weights from config (Table 2 defaults)."""

from marine_marl.rewards.terms import RewardConfig, RewardTerms, compute_rewards

__all__ = ["RewardConfig", "RewardTerms", "compute_rewards"]
