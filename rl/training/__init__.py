"""The PPO training loop over rsl-rl-lib (:mod:`.loop`)."""
