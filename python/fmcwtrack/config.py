"""RadarConfig (bound from C++), its TI .cfg / mmWave Studio JSON loaders, board presets and
antenna geometry files.

The geometry (TX and RX positions in half wavelengths, azimuth and elevation) lives in the C++
``RadarConfig``; ``RadarConfig.board_names()`` lists the presets, ``from_ti_cfg(path,
board=...)`` or ``antenna=FILE.toml`` attaches one. A config with 3 TX, or two slots on one TX,
has no default geometry: using it without a board is an error (see docs/detect.md).
"""

from __future__ import annotations

import copy
import os

from ._core import RadarConfig, StatusError, parse_ti_cfg, ti_cfg_lines
from .errors import FmcwtrackError

_ANTENNA_KEYS = {"name", "tx", "rx", "azimuth_sign"}
_CALIBRATION_KEYS = {"range_bias_m", "gain"}


def _read_text(path) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read config: {e.strerror or e}") from None


def _positions(value, path, key):
    if not isinstance(value, list) or not value:
        raise FmcwtrackError(f"{path}: [antenna] {key}: must be a list of [az, el] pairs")
    out = []
    for i, p in enumerate(value):
        if (
            not isinstance(p, list)
            or len(p) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)
        ):
            raise FmcwtrackError(
                f"{path}: [antenna] {key}[{i}]: must be [az, el] in half wavelengths"
            )
        out.append((float(p[0]), float(p[1])))
    return out


def load_antenna(path: str | os.PathLike) -> dict:
    """Reads a geometry TOML: ``[antenna]`` name, tx, rx (lists of [az, el] in half
    wavelengths), azimuth_sign; optional ``[calibration]`` range_bias_m and gain (one [re, im]
    per virtual element, [tx][rx] by physical antennas)."""
    import tomllib

    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read antenna file: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise FmcwtrackError(f"{path}: not valid TOML: {e}") from None
    unknown = set(data) - {"antenna", "calibration"}
    if unknown:
        raise FmcwtrackError(f"{path}: unknown table or key {sorted(unknown)[0]!r}")
    ant = data.get("antenna")
    if not isinstance(ant, dict):
        raise FmcwtrackError(f"{path}: needs an [antenna] table with tx and rx")
    bad = set(ant) - _ANTENNA_KEYS
    if bad:
        raise FmcwtrackError(f"{path}: [antenna]: unknown key {sorted(bad)[0]!r}")
    for key in ("tx", "rx"):
        if key not in ant:
            raise FmcwtrackError(f"{path}: [antenna]: missing key {key!r}")
    out = {
        "name": str(ant.get("name", os.path.splitext(os.path.basename(os.fspath(path)))[0])),
        "tx": _positions(ant["tx"], path, "tx"),
        "rx": _positions(ant["rx"], path, "rx"),
        "azimuth_sign": ant.get("azimuth_sign"),
    }
    if len(out["tx"]) > 4 or len(out["rx"]) > 4:
        raise FmcwtrackError(f"{path}: [antenna]: at most 4 TX and 4 RX")
    if out["azimuth_sign"] not in (None, 1, -1):
        raise FmcwtrackError(f"{path}: [antenna] azimuth_sign: must be 1 or -1")
    cal = data.get("calibration")
    if cal is not None:
        if not isinstance(cal, dict):
            raise FmcwtrackError(f"{path}: [calibration] must be a table")
        bad = set(cal) - _CALIBRATION_KEYS
        if bad:
            raise FmcwtrackError(f"{path}: [calibration]: unknown key {sorted(bad)[0]!r}")
        bias = cal.get("range_bias_m", 0.0)
        if not isinstance(bias, (int, float)) or isinstance(bias, bool):
            raise FmcwtrackError(f"{path}: [calibration] range_bias_m: must be a number")
        gain = cal.get("gain")
        gains = None
        if gain is not None:
            pairs = _positions(gain, path, "gain") if isinstance(gain, list) else None
            if pairs is None or len(pairs) != len(out["tx"]) * 4:
                raise FmcwtrackError(
                    f"{path}: [calibration] gain: needs {len(out['tx']) * 4} [re, im] pairs "
                    "(TX-major, 4 RX each)"
                )
            gains = [complex(a, b) for a, b in pairs]
        out["calibration"] = (float(bias), gains)
    return out


def _apply_antenna(cfg, spec: dict, source: str) -> None:
    try:
        cfg.set_antenna(spec["tx"], spec["rx"], spec["name"])
    except StatusError as e:
        raise FmcwtrackError(f"{source}: {e}") from None
    if spec.get("azimuth_sign") is not None:
        cfg.azimuth_sign = int(spec["azimuth_sign"])
    if "calibration" in spec:
        bias, gains = spec["calibration"]
        cfg.set_calibration(bias, gains if gains is not None else [])


def _check_fit(cfg, lines: dict, source: str) -> None:
    """The cfg's enabled TX/RX must exist on the board: errors name file, line and field."""
    tx_n, rx_n = cfg.antenna_tx_count, cfg.antenna_rx_count
    board = cfg.board
    for slot, tx in enumerate(cfg.tx_order):
        if tx >= tx_n:
            line = lines["slots"][slot] if slot < len(lines["slots"]) else lines["channel"]
            raise FmcwtrackError(
                f"{source}:{line}: chirpCfg.txEnable: TX{tx} is not on board {board} "
                f"(it has TX0..TX{tx_n - 1})"
            )
    tx_mask, rx_mask = lines["tx_mask"], lines["rx_mask"]
    if tx_mask >> tx_n:
        raise FmcwtrackError(
            f"{source}:{lines['channel']}: channelCfg.txChannelEn: mask {tx_mask} enables a TX "
            f"that board {board} does not have (it has {tx_n} TX)"
        )
    if rx_mask >> rx_n:
        raise FmcwtrackError(
            f"{source}:{lines['channel']}: channelCfg.rxChannelEn: mask {rx_mask} enables an RX "
            f"that board {board} does not have (it has {rx_n} RX)"
        )
    if cfg.calibration_tx_count and cfg.calibration_tx_count < max(cfg.tx_order) + 1:
        raise FmcwtrackError(
            f"{source}:{lines['comp']}: compRangeBiasAndRxChanPhase: gives {cfg.calibration_tx_count}"
            f" TX rows, the config uses TX{max(cfg.tx_order)}"
        )


def check_virtual_array(cfg, source: str) -> None:
    """Raises FmcwtrackError "source: board: ..." if the config has no usable virtual array."""
    try:
        cfg.virtual_array()
    except StatusError as e:
        raise FmcwtrackError(f"{source}: {e}") from None


def with_geometry(cfg, board=None, antenna=None):
    """A copy of ``cfg`` with the geometry of a board preset or of an antenna TOML (or none)."""
    out = copy.copy(cfg)
    if board is not None:
        if board not in RadarConfig.board_names():
            raise FmcwtrackError(
                f"unknown board {board!r} (boards: {', '.join(RadarConfig.board_names())})"
            )
        out.set_board(board)
    elif antenna is not None:
        _apply_antenna(out, load_antenna(antenna), os.fspath(antenna))
    return out


def _with_board(cfg, board=None, antenna=None, source: str = "<config>", lines=None):
    """A copy of ``cfg`` with a board preset or an antenna TOML applied (at most one)."""
    if board is not None and antenna is not None:
        raise FmcwtrackError("give a board or an antenna file, not both")
    out = with_geometry(cfg, board, antenna)
    if lines is not None and (board is not None or antenna is not None):
        _check_fit(out, lines, source)
    check_virtual_array(out, source)
    return out


def _from_ti_cfg(
    path: str | os.PathLike, board: str | None = None, antenna: str | os.PathLike | None = None
) -> RadarConfig:
    """Reads a TI mmWave SDK CLI config (.cfg) or a mmWave Studio JSON setup (``*.mmwave.json``
    or the ``*.setup.json`` that names it). ``board`` (a preset name) or ``antenna`` (a geometry
    TOML) attaches the antenna geometry; the cfg's TX/RX must fit it. Errors name the file, the
    line and the field. Without a board, a 3-TX config parses but has no virtual array: using it
    raises the error that asks for ``--board`` / ``--antenna``."""
    name = os.fspath(path)
    if name.lower().endswith(".json"):
        from .io.mmwave_studio import json_to_ti_cfg

        text, name = json_to_ti_cfg(path)
    else:
        text = _read_text(path)
    cfg = parse_ti_cfg(text, name)
    if board is None and antenna is None:
        return cfg
    return _with_board(cfg, board, antenna, name, ti_cfg_lines(text))


def _from_ti_cfg_text(text: str, source: str = "<cfg>", board: str | None = None) -> RadarConfig:
    cfg = parse_ti_cfg(text, source)
    if board is None:
        return cfg
    return _with_board(cfg, board, None, source, ti_cfg_lines(text))


def _board_names() -> list[str]:
    from ._core import board_names

    return list(board_names())


RadarConfig.from_ti_cfg = staticmethod(_from_ti_cfg)
RadarConfig.from_ti_cfg_text = staticmethod(_from_ti_cfg_text)
RadarConfig.board_names = staticmethod(_board_names)
RadarConfig.with_board = staticmethod(_with_board)

__all__ = ["RadarConfig", "check_virtual_array", "load_antenna"]
