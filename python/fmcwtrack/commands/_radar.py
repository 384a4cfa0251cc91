"""The radar options every command that reads a TI .cfg shares: --cfg, --board, --antenna."""

from __future__ import annotations


def add_board_arguments(p, cfg: bool = True) -> None:
    """Adds --board NAME / --antenna FILE.toml (mutually exclusive), and --cfg if ``cfg``."""
    from ..config import RadarConfig

    if cfg:
        p.add_argument(
            "--cfg",
            metavar="RADAR.cfg",
            help="TI mmWave SDK CLI config, or mmWave Studio *.mmwave.json / *.setup.json "
            "(default: built-in AWR1642)",
        )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--board",
        metavar="NAME",
        help="antenna geometry of a TI board: " + ", ".join(RadarConfig.board_names()),
    )
    g.add_argument(
        "--antenna",
        metavar="FILE.toml",
        help="antenna geometry file of a custom board ([antenna] tx = [[az, el], ...], rx = ...)",
    )


def add_iq_swap_arguments(p) -> None:
    """--iq-swap / --no-iq-swap (mutually exclusive; unset: the config's own I/Q order)."""
    swap = p.add_mutually_exclusive_group()
    swap.add_argument(
        "--iq-swap",
        dest="iq_swap",
        action="store_true",
        default=None,
        help="samples are Q before I (overrides the config)",
    )
    swap.add_argument(
        "--no-iq-swap",
        dest="iq_swap",
        action="store_false",
        help="samples are I before Q (overrides the config)",
    )


def load_radar(args, default=None):
    """The RadarConfig of --cfg (or ``default``, or the built-in one) with --board/--antenna
    applied; checks that the virtual array is defined (a 3-TX config needs a board). Without
    --cfg, a board runs the built-in chirp on all its TX."""
    from ..config import RadarConfig, check_virtual_array

    board = getattr(args, "board", None)
    antenna = getattr(args, "antenna", None)
    path = getattr(args, "cfg", None)
    if path:
        cfg = RadarConfig.from_ti_cfg(path, board=board, antenna=antenna)
        check_virtual_array(cfg, str(path))
        return cfg
    cfg = default if default is not None else RadarConfig.default()
    if board is None and antenna is None:
        return cfg
    # No .cfg: the built-in chirp on every TX of the board, in TI's slot order (TX0, TX2, TX1).
    from ..sim.scenario import radar_for_board

    out = radar_for_board(cfg, board=board, antenna=antenna)
    check_virtual_array(out, str(antenna) if antenna else f"board {board}")
    return out
