"""Plots for radar engineers (matplotlib, imported lazily so the core API does not need it).

- ``bev``: bird's-eye view of detections, clusters, tracks and truth (PNG), and an animated GIF.
- ``range_doppler``: a range-Doppler map in dB with CFAR detections.
- ``bars``: grouped metric bars.
Every function writes atomically and returns the path it wrote.
"""

from .bars import metric_bars
from .bev import animate_bev, bev_png
from .range_doppler import range_doppler_png

__all__ = ["animate_bev", "bev_png", "metric_bars", "range_doppler_png"]
