"""The training environment: :class:`rl.env.mimic.MimicEnv` (batched MuJoCo, observations, AdaMimic rewards),
with domain randomisation (:mod:`.randomization`), command boxes (:mod:`.commands`), the target curriculum
(:mod:`.curriculum`), the cadence re-make (:mod:`.cadence`) and the left/right mirror (:mod:`.symmetry`)."""
