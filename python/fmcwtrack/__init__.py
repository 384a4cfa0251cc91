"""fmcwtrack: automotive FMCW radar perception, from raw ADC captures to tracked targets.

The algorithms live in the C++ core (``fmcwtrack._core``); this package is a thin layer of
numpy-in, numpy-out functions, file formats and the ``fmcwtrack`` command line.
Frames and signs: see ``fmcwtrack.conventions`` (y along boresight, x to the right, radial
velocity positive when receding).
"""

from . import _core, conventions
from .cluster import ClusterParams, cluster_points
from .config import RadarConfig
from .detect import Detector, DetectParams
from .errors import FmcwtrackError
from .track import Tracker, TrackParams

__version__ = _core.__version__

__all__ = [
    "ClusterParams",
    "DetectParams",
    "Detector",
    "FmcwtrackError",
    "RadarConfig",
    "TrackParams",
    "Tracker",
    "__version__",
    "cluster_points",
    "conventions",
]
