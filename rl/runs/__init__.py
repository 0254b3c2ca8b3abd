"""The run folder: config, checkpoints, progress and physics, and the exported policy; its learning
curves (:mod:`.curves`)."""
