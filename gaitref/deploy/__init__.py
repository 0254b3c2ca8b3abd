"""Running an exported policy the way a robot would, without torch: the policy file, the controller and the
single-robot loop of ``gaitref play`` (:mod:`.player`)."""
