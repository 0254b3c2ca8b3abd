"""Grids of training runs (:mod:`.sweep`, ``gaitref sweep run``) and their report (:mod:`.report`)."""
