"""The training environment: :class:`rl.env.mimic.MimicEnv` (batched MuJoCo, observations, AdaMimic rewards),
with domain randomisation (:mod:`.randomization`), command boxes (:mod:`.commands`), the target curriculum
(:mod:`.curriculum`), the cadence re-make (:mod:`.cadence`), the left/right mirror (:mod:`.symmetry`), the
adaptive anchor (:mod:`.anchor`), the gait cycle's mean velocity (:mod:`.cycle_mean`) and the steered clock's
start (:mod:`.clock_start`)."""
