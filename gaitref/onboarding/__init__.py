"""Onboarding a robot from its URDF: a first spec (:mod:`.init`, ``gaitref robot init``) and the check that
it is ready (:mod:`.check`, ``gaitref robot check``)."""
