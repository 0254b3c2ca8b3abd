"""gaitref: casual gait references and AdaMimic reinforcement learning for legged robots
(AdaMimic: Zhang, Wu, Ma and Su, *Adaptive Mimic*, L4DC 2022).

Public API (heavy modules load on first use):

- :func:`gaitref.robot.load_robot` -- a robot from a built-in name or a URDF + spec.
- :class:`gaitref.authoring.gait.GaitParams` -- the command and the shape of a reference.
- :func:`gaitref.authoring.reference.make_reference`, :func:`gaitref.authoring.reference.save`,
  :func:`gaitref.authoring.reference.load` -- author, write and read reference files.
- :mod:`gaitref.errors` -- the exception hierarchy.
"""

from gaitref._version import __version__
from gaitref.errors import GaitrefError

__all__ = ["GaitrefError", "__version__"]
