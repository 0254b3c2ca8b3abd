"""Defaults that several parts of gaitref share, each stated once (no imports: the CLI reads them at start-up).

The lengths of the evaluations that judge "walks" (:mod:`gaitref.criterion`):
"""

#: A reported verdict (``gaitref eval``, a sweep's final evaluation, the benchmarks): robots evaluated at once
#: from random phases of the reference, and seconds, deterministic.
VERDICT_ROBOTS = 16
VERDICT_SECONDS = 20.0
#: Training's periodic evaluation (every ``eval_interval`` iterations; a first walk is confirmed at once by a
#: second one from other start states): seconds, with :data:`VERDICT_ROBOTS` robots. As long as a reported
#: verdict's, since the first crossing and the first stable walk in ``walking.json`` are reported verdicts.
PERIODIC_SECONDS = VERDICT_SECONDS
