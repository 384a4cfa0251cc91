"""RadarConfig (bound from C++) and its TI .cfg loader."""

from __future__ import annotations

import os

from ._core import RadarConfig, parse_ti_cfg
from .errors import FmcwtrackError


def _from_ti_cfg(path: str | os.PathLike) -> RadarConfig:
    """Reads a TI mmWave SDK CLI config file. Errors name the file, line and field."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read config: {e.strerror or e}") from None
    return parse_ti_cfg(text, str(path))


def _from_ti_cfg_text(text: str, source: str = "<cfg>") -> RadarConfig:
    return parse_ti_cfg(text, source)


RadarConfig.from_ti_cfg = staticmethod(_from_ti_cfg)
RadarConfig.from_ti_cfg_text = staticmethod(_from_ti_cfg_text)

__all__ = ["RadarConfig"]
