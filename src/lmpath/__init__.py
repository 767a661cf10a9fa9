"""lmpath: plan UAV search missions from a semantic prior.

A QGroundControl ``.plan`` and a target word go in; a search mission that finds the target sooner
comes out. See :mod:`lmpath.pipeline` for the order of the stages.
"""

from lmpath.errors import LmpathError
from lmpath.params import Params

__version__ = "0.1.0"

__all__ = ["LmpathError", "Params", "__version__"]
