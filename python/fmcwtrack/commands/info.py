"""fmcwtrack info: print a radar configuration and what follows from it."""

from __future__ import annotations

NAME = "info"
HELP = "print the radar parameters of a TI .cfg (or of the built-in default)"
ORDER = 90
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()


def add_arguments(p):
    from ._radar import add_board_arguments

    add_board_arguments(p)


def _pos(v: float) -> str:
    return f"{v:g}"


def describe_array(cfg) -> list[tuple[str, str]]:
    """Rows for the board and its virtual array (slot: TX -> positions, in half wavelengths)."""
    va = cfg.virtual_array()
    if cfg.has_board_geometry:
        board = cfg.board
    elif cfg.num_tx == 2:
        board = f"{cfg.board} (the default for a 2-TX config; --board or --antenna for another)"
    else:
        board = f"{cfg.board} (the default)"
    rows = [("board", board)]
    n_rx = cfg.num_rx
    for slot, tx in enumerate(cfg.tx_order):
        els = range(slot * n_rx, (slot + 1) * n_rx)
        pos = " ".join(
            f"({_pos(va['az'][n])},{_pos(va['el'][n])})" + ("" if va["used"][n] else "dup")
            for n in els
        )
        rows.append((f"slot {slot}: TX{tx} x RX{list(cfg.rx_channels)}", pos))
    n_az = sum(va["azimuth_row"])
    rows.append(
        (
            "virtual array",
            f"{sum(va['used'])} distinct of {len(va['az'])} elements (az, el in lambda/2); "
            f"azimuth row {n_az} elements"
            + ("" if va["azimuth_uniform"] else " (non-uniform: fft only)")
            + (", elevation: yes" if va["has_elevation"] else ", elevation: no"),
        )
    )
    if cfg.calibration_tx_count or cfg.range_bias_m:
        import numpy as np

        g = np.asarray(cfg.channel_gains)
        rows.append(
            (
                "calibration",
                f"range bias {cfg.range_bias_m:g} m, {len(g)} channel gains"
                + (
                    f" (phase {np.degrees(np.angle(g)).min():.1f}..{np.degrees(np.angle(g)).max():.1f} deg)"
                    if len(g)
                    else ""
                ),
            )
        )
    return rows


def describe(cfg) -> str:
    rows = [
        ("start frequency", f"{cfg.start_freq_hz / 1e9:.3f} GHz"),
        ("chirp slope", f"{cfg.slope_hz_per_s / 1e12:.3f} MHz/us"),
        ("samples per chirp", f"{cfg.samples_per_chirp} @ {cfg.sample_rate_hz / 1e6:.3f} Msps"),
        (
            "idle / ADC start / ramp end",
            f"{cfg.idle_time_s * 1e6:.2f} / {cfg.adc_start_time_s * 1e6:.2f} / {cfg.ramp_end_time_s * 1e6:.2f} us",
        ),
        (
            "TX order (TDM), RX",
            f"{cfg.tx_order}, {cfg.num_rx} RX -> {cfg.virtual_elements} virtual elements",
        ),
        (
            "loops per frame, frame period",
            f"{cfg.loops_per_frame}, {cfg.frame_period_s * 1e3:.1f} ms",
        ),
        ("wavelength", f"{cfg.wavelength_m * 1e3:.4f} mm"),
        ("range resolution / max", f"{cfg.range_resolution_m:.4f} m / {cfg.max_range_m:.2f} m"),
        (
            "velocity resolution / max",
            f"{cfg.velocity_resolution_m_per_s:.4f} m/s / +-{cfg.max_velocity_m_per_s:.3f} m/s",
        ),
        ("frame size", f"{cfg.frame_bytes} bytes"),
        (
            "DCA1000 sample order",
            "Q before I (I/Q swap, adcbufCfg SampleSwap 1)"
            if cfg.iq_swap
            else "I before Q (no I/Q swap, adcbufCfg SampleSwap 0)",
        ),
        (
            "azimuth sign",
            f"{cfg.azimuth_sign:+d}" + (" (mirrored array)" if cfg.azimuth_sign < 0 else ""),
        ),
    ]
    try:
        rows += describe_array(cfg)
    except ValueError as e:  # no virtual array without a board: say so
        rows.append(("board", str(e)))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def run(args) -> int:
    from ._radar import load_radar

    cfg = load_radar(args)
    print(describe(cfg))
    return 0
