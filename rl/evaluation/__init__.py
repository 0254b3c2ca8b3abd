"""Evaluating policies: deterministic walking rollouts (:mod:`.rollout`), a run's policy evaluated
(:mod:`.policy`), command schedules and maps of a box (:mod:`.box`) and robustness sweeps (:mod:`.robustness`)."""
