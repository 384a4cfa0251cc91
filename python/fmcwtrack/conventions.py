"""The project's one statement of frames, signs and units (mirrors core/units_and_frames.hpp).

- Radar frame: y along boresight, x to the right (seen from above), metres.
- Azimuth: radians from +y toward +x, so x = r*sin(az), y = r*cos(az). CSV files use radians.
- Radial velocity: m/s, positive when the target recedes.
- World frame: the radar frame at the first frame. Yaw rate: rad/s, positive counter-clockwise
  seen from above.
- Ego velocity (vx, vy): the radar's own velocity over the ground, in its own frame.
- Amplitude and SNR: dB. Time: seconds.
"""

from __future__ import annotations

import numpy as np

SPEED_OF_LIGHT = 299_792_458.0


def polar_to_xy(range_m, azimuth_rad):
    """(range, azimuth) -> (x, y) in the radar frame."""
    return range_m * np.sin(azimuth_rad), range_m * np.cos(azimuth_rad)


def xy_to_polar(x, y):
    """(x, y) -> (range, azimuth) in the radar frame."""
    return np.hypot(x, y), np.arctan2(x, y)


def static_radial_velocity(vx, vy, azimuth_rad):
    """Radial velocity of a static reflector seen from a radar moving at (vx, vy): eq. (11)."""
    return -(vx * np.sin(azimuth_rad) + vy * np.cos(azimuth_rad))
