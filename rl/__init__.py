"""Reinforcement learning (AdaMimic PPO; Zhang et al., L4DC 2022) on gaitref references."""
