"""fmcwtrack info: print a radar configuration and what follows from it."""

from __future__ import annotations

NAME = "info"
HELP = "print the radar parameters of a TI .cfg (or of the built-in default)"
ORDER = 90
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()


def add_arguments(p):
    p.add_argument(
        "--cfg", metavar="RADAR.cfg", help="TI mmWave SDK CLI config (default: built-in AWR1642)"
    )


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
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def run(args) -> int:
    from ..config import RadarConfig

    cfg = RadarConfig.from_ti_cfg(args.cfg) if args.cfg else RadarConfig.default()
    print(describe(cfg))
    return 0
