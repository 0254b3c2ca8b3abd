"""Reinforcement learning (AdaMimic PPO) on gaitref references."""
