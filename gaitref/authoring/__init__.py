"""Authoring casual references: the command and gait (:mod:`.gait`), keyframes (:mod:`.keyframes`),
fifth-order Bezier paths (:mod:`.bezier`), Pinocchio IK (:mod:`.ik`), the reference file (:mod:`.reference`)
and gait libraries over a box of commands (:mod:`.library`)."""
