"""MuJoCo physics: the scene built from a robot (:mod:`.scene`), foot contacts (:mod:`.contacts`), the
reference's frame per control step (:mod:`.timing`), the open-loop check (:mod:`.playback`, ``gaitref check``)
and offscreen video (:mod:`.video`)."""
