"""
fmcwtrack C++ core
"""

from __future__ import annotations

import collections.abc
import os
import typing

import numpy
import numpy.dtypes
import numpy.typing

__all__: list[str] = [
    "ClusterParams",
    "ClusterStats",
    "Clusterer",
    "DETECTION_DTYPE",
    "Detector",
    "DetectorCapacity",
    "DetectorParams",
    "EgoParams",
    "PerceptionChain",
    "RadarConfig",
    "RangeDoppler",
    "StatusError",
    "TrackerCapacity",
    "TrackerParams",
    "angle_spectrum",
    "board_names",
    "ca_cfar_pfa",
    "ca_cfar_scale",
    "cfar",
    "cluster_features_dtype",
    "compute_cluster_features",
    "decode_dca1000_frame",
    "ego_estimate",
    "ego_integrate_poses",
    "ego_separate_static",
    "ego_to_radar",
    "ego_to_world",
    "encode_dca1000_frame",
    "estimate_angles",
    "fft_backend",
    "linear_sum_assignment",
    "make_window",
    "parse_ti_cfg",
    "parse_ti_cfg_processing",
    "ti_cfg_lines",
]

class StatusError(ValueError):
    pass

class RadarConfig:
    """
    Chirp and array parameters of an FMCW TDM-MIMO radar. Defaults: the paper's AWR1642-like radar
    (4 RX, 2 TX TDM, 256 samples at 6.25 Msps, 30 MHz/us, 128 loops, 50 ms frames).
    """

    iq_swap: bool
    @staticmethod
    def board_names() -> list[str]: ...
    @staticmethod
    def default() -> RadarConfig:
        """
        The built-in default radar.
        """
    @staticmethod
    def from_ti_cfg(
        path: str | os.PathLike, board: str | None = None, antenna: str | os.PathLike | None = None
    ) -> RadarConfig:
        """
        Reads a TI mmWave SDK CLI config (.cfg) or a mmWave Studio JSON setup (``*.mmwave.json``
            or the ``*.setup.json`` that names it). ``board`` (a preset name) or ``antenna`` (a geometry
            TOML) attaches the antenna geometry; the cfg's TX/RX must fit it. Errors name the file, the
            line and the field. Without a board, a 3-TX config parses but has no virtual array: using it
            raises the error that asks for ``--board`` / ``--antenna``.
        """
    @staticmethod
    def from_ti_cfg_text(
        text: str, source: str = "<cfg>", board: str | None = None
    ) -> RadarConfig: ...
    @staticmethod
    def with_board(cfg, board=None, antenna=None, source: str = "<config>", lines=None):
        """
        A copy of ``cfg`` with a board preset or an antenna TOML applied (at most one).
        """
    def __copy__(self) -> RadarConfig: ...
    def __deepcopy__(self, memo: dict) -> RadarConfig: ...
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    def clear_antenna(self) -> None:
        """
        Detaches the geometry (the default 2-TX line applies).
        """
    def set_antenna(
        self,
        tx: collections.abc.Sequence[
            tuple[
                typing.SupportsFloat | typing.SupportsIndex,
                typing.SupportsFloat | typing.SupportsIndex,
            ]
        ],
        rx: collections.abc.Sequence[
            tuple[
                typing.SupportsFloat | typing.SupportsIndex,
                typing.SupportsFloat | typing.SupportsIndex,
            ]
        ],
        name: str = "custom",
    ) -> None:
        """
        Attaches a user geometry: (az, el) per TX and per RX, in half wavelengths.
        """
    def set_board(self, name: str) -> None:
        """
        Attaches the antenna geometry of a board preset.
        """
    def set_calibration(
        self,
        range_bias_m: typing.SupportsFloat | typing.SupportsIndex,
        gains: collections.abc.Sequence[
            complex | typing.SupportsComplex | typing.SupportsFloat | typing.SupportsIndex
        ],
    ) -> None:
        """
        compRangeBiasAndRxChanPhase: range bias [m] and one complex gain per virtual element [tx][rx] by physical antennas (4 per TX row; empty = unity).
        """
    def validate(self) -> None:
        """
        Raises StatusError naming the first invalid field.
        """
    def virtual_array(self) -> dict:
        """
        The virtual elements in cube order (n = slot * num_rx + r): dict of lists slot, tx, rx, az, el [half wavelengths], used (False: duplicate position), azimuth_row; has_elevation, azimuth_uniform. Raises StatusError when the config needs a board.
        """
    @property
    def adc_start_time_s(self) -> float: ...
    @adc_start_time_s.setter
    def adc_start_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def antenna_rx(self) -> list[tuple[float, float]]:
        """
        (az, el) of each physical RX [half wavelengths]; empty without a geometry.
        """
    @property
    def antenna_rx_count(self) -> int: ...
    @property
    def antenna_tx(self) -> list[tuple[float, float]]:
        """
        (az, el) of each physical TX [half wavelengths]; empty without a geometry.
        """
    @property
    def antenna_tx_count(self) -> int: ...
    @property
    def azimuth_sign(self) -> int: ...
    @azimuth_sign.setter
    def azimuth_sign(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def board(self) -> str:
        """
        Board preset or geometry-file name; awr1642boost when no geometry is attached.
        """
    @property
    def calibration_tx_count(self) -> int: ...
    @property
    def channel_gains(self) -> list[complex]:
        """
        Calibration gains [tx][rx] (TX-major, 4 per TX); empty = unity.
        """
    @property
    def chirp_period_s(self) -> float: ...
    @property
    def chirps_per_frame(self) -> int: ...
    @property
    def frame_bytes(self) -> int: ...
    @property
    def frame_period_s(self) -> float: ...
    @frame_period_s.setter
    def frame_period_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def has_board_geometry(self) -> bool:
        """
        True when a board preset or a geometry file is attached.
        """
    @property
    def idle_time_s(self) -> float: ...
    @idle_time_s.setter
    def idle_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def loop_period_s(self) -> float: ...
    @property
    def loops_per_frame(self) -> int: ...
    @loops_per_frame.setter
    def loops_per_frame(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def max_range_m(self) -> float: ...
    @property
    def max_velocity_m_per_s(self) -> float: ...
    @property
    def num_rx(self) -> int: ...
    @num_rx.setter
    def num_rx(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def num_tx(self) -> int: ...
    @num_tx.setter
    def num_tx(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def ramp_end_time_s(self) -> float: ...
    @ramp_end_time_s.setter
    def ramp_end_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def range_bias_m(self) -> float: ...
    @property
    def range_resolution_m(self) -> float: ...
    @property
    def rx_channels(self) -> list[int]:
        """
        Physical RX of each cube channel (setting it also sets num_rx).
        """
    @rx_channels.setter
    def rx_channels(
        self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
    ) -> None: ...
    @property
    def sample_rate_hz(self) -> float: ...
    @sample_rate_hz.setter
    def sample_rate_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def samples_per_chirp(self) -> int: ...
    @samples_per_chirp.setter
    def samples_per_chirp(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def slope_hz_per_s(self) -> float: ...
    @slope_hz_per_s.setter
    def slope_hz_per_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def start_freq_hz(self) -> float: ...
    @start_freq_hz.setter
    def start_freq_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def tx_order(self) -> list[int]:
        """
        Physical TX of each TDM slot within a loop (setting it also sets num_tx).
        """
    @tx_order.setter
    def tx_order(
        self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
    ) -> None: ...
    @property
    def velocity_resolution_m_per_s(self) -> float: ...
    @property
    def virtual_elements(self) -> int: ...
    @property
    def wavelength_m(self) -> float: ...

class DetectorParams:
    """
    Tunables of the detection chain (flat view of the C++ struct).
    """

    angle_method: str
    capon_forward_backward: bool
    cfar_mode: str
    cfar_threshold: str
    cfar_type: str
    dc_removal: str
    doppler_window: str
    peak_selection: str
    range_window: str
    static_clutter_removal: bool
    tdm_compensation: bool
    def __init__(self) -> None: ...
    @property
    def angle_bins(self) -> int: ...
    @angle_bins.setter
    def angle_bins(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def capon_doppler_span(self) -> int: ...
    @capon_doppler_span.setter
    def capon_doppler_span(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def capon_loading(self) -> float: ...
    @capon_loading.setter
    def capon_loading(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def capon_subarray(self) -> int: ...
    @capon_subarray.setter
    def capon_subarray(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def cfar_guard_doppler(self) -> int: ...
    @cfar_guard_doppler.setter
    def cfar_guard_doppler(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def cfar_guard_range(self) -> int: ...
    @cfar_guard_range.setter
    def cfar_guard_range(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def cfar_os_rank(self) -> float: ...
    @cfar_os_rank.setter
    def cfar_os_rank(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def cfar_pfa(self) -> float: ...
    @cfar_pfa.setter
    def cfar_pfa(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def cfar_threshold_db(self) -> float: ...
    @cfar_threshold_db.setter
    def cfar_threshold_db(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def cfar_window_doppler(self) -> int: ...
    @cfar_window_doppler.setter
    def cfar_window_doppler(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def cfar_window_range(self) -> int: ...
    @cfar_window_range.setter
    def cfar_window_range(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def dc_calibration_chirps(self) -> int: ...
    @dc_calibration_chirps.setter
    def dc_calibration_chirps(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def dc_far_bins(self) -> int: ...
    @dc_far_bins.setter
    def dc_far_bins(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def dc_near_bins(self) -> int: ...
    @dc_near_bins.setter
    def dc_near_bins(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def fov_deg(self) -> float: ...
    @fov_deg.setter
    def fov_deg(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_angles_per_cell(self) -> int: ...
    @max_angles_per_cell.setter
    def max_angles_per_cell(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def max_range_m(self) -> float: ...
    @max_range_m.setter
    def max_range_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_range_m(self) -> float: ...
    @min_range_m.setter
    def min_range_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_snr_db(self) -> float: ...
    @min_snr_db.setter
    def min_snr_db(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def multi_peak_db(self) -> float: ...
    @multi_peak_db.setter
    def multi_peak_db(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def pool_doppler(self) -> int: ...
    @pool_doppler.setter
    def pool_doppler(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def pool_range(self) -> int: ...
    @pool_range.setter
    def pool_range(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def range_edge_far_bins(self) -> int: ...
    @range_edge_far_bins.setter
    def range_edge_far_bins(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def range_edge_near_bins(self) -> int: ...
    @range_edge_near_bins.setter
    def range_edge_near_bins(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def sidelobe_margin_db(self) -> float: ...
    @sidelobe_margin_db.setter
    def sidelobe_margin_db(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class DetectorCapacity:
    """
    Per-frame capacities of the detector.
    """
    def __init__(self) -> None: ...
    @property
    def max_detections(self) -> int: ...
    @max_detections.setter
    def max_detections(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def max_peaks(self) -> int: ...
    @max_peaks.setter
    def max_peaks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class Detector:
    """
    The detection chain, configured once; process() per frame.
    """
    def __init__(
        self, config: RadarConfig, params: DetectorParams = ..., capacity: DetectorCapacity = ...
    ) -> None: ...
    def cfar_mask(self) -> numpy.ndarray:
        """
        Zero-copy uint8 (range, Doppler) CFAR hit mask of the last frame.
        """
    def noise_map(self) -> numpy.ndarray:
        """
        Zero-copy linear CFAR noise estimate of the last frame.
        """
    def power_map(self) -> numpy.ndarray:
        """
        Zero-copy linear power map of the last frame.
        """
    def process(self, cube: numpy.ndarray) -> numpy.ndarray:
        """
        complex64 (chirp, rx, sample) -> structured array of detections
        """
    def range_doppler_map(self) -> numpy.ndarray:
        """
        Zero-copy, read-only (range, Doppler) power map in dB of the last frame (unshifted Doppler axis); valid until the next process().
        """
    def reset_dc_calibration(self) -> None:
        """
        dc_removal = calibration: forget the measured DC signature.
        """
    def sidelobe_envelopes(
        self,
    ) -> tuple[
        numpy.typing.NDArray[numpy.float32],
        numpy.typing.NDArray[numpy.float32],
        numpy.typing.NDArray[numpy.float32],
    ]:
        """
        (range, Doppler, angle) worst-case sidelobe envelopes, linear power relative to the peak, by bin offset 0..n/2 (sidelobe mode; zeros in pooling mode).
        """
    def spectrum(self) -> numpy.ndarray:
        """
        Zero-copy complex (range, element, Doppler) spectrum of the last frame.
        """
    @property
    def frames(self) -> int: ...
    @property
    def stats(self) -> dict: ...

class RangeDoppler:
    """
    Steps 1-4 alone: windows, FFTs, integration.
    """
    def __init__(self, config: RadarConfig, params: DetectorParams = ...) -> None: ...
    def power(self) -> numpy.ndarray: ...
    def power_db(self) -> numpy.ndarray: ...
    def process(self, arg0: numpy.ndarray) -> int: ...
    def spectrum(self) -> numpy.ndarray: ...
    def transform(self, arg0: numpy.ndarray) -> int:
        """
        Windowed range and Doppler FFTs only; returns the count of non-finite samples.
        """
    @property
    def doppler_window(self) -> numpy.ndarray: ...
    @property
    def range_window(self) -> numpy.ndarray: ...

class ClusterParams:
    """
    Tunables of Algorithm 1 / DBSCAN (see cpp/include/fmcwtrack/cluster/dbscan.hpp for the rules).
    mode is "paper" or "standard"; gate_reference is "reaching" or "seed".
    """

    amplitude_gate: bool
    amplitude_noise_rule: bool
    gate_reference: str
    mode: str
    velocity_gate: bool
    def __init__(self) -> None: ...
    def validate(self) -> None:
        """
        Raises StatusError naming the first invalid field.
        """
    @property
    def amplitude_threshold_db(self) -> float: ...
    @amplitude_threshold_db.setter
    def amplitude_threshold_db(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def eps_m(self) -> float: ...
    @eps_m.setter
    def eps_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_box_azimuth_rad(self) -> float: ...
    @min_box_azimuth_rad.setter
    def min_box_azimuth_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_box_range_m(self) -> float: ...
    @min_box_range_m.setter
    def min_box_range_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_pts(self) -> int: ...
    @min_pts.setter
    def min_pts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def min_strong_cluster_size(self) -> int: ...
    @min_strong_cluster_size.setter
    def min_strong_cluster_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def velocity_scale_s(self) -> float | None:
        """
        Velocity scale alpha (s), or None for the mode's default (4 s in paper mode, 0 in standard mode).
        """
    @velocity_scale_s.setter
    def velocity_scale_s(
        self, arg0: typing.SupportsFloat | typing.SupportsIndex | None
    ) -> None: ...
    @property
    def velocity_threshold_mps(self) -> float: ...
    @velocity_threshold_mps.setter
    def velocity_threshold_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class ClusterStats:
    """
    Counts and overflow flags of one clustered frame.
    """
    def __repr__(self) -> str: ...
    @property
    def cluster_overflow(self) -> bool: ...
    @property
    def clusters(self) -> int: ...
    @property
    def clusters_dropped(self) -> int: ...
    @property
    def core_plots(self) -> int: ...
    @property
    def dissolved_clusters(self) -> int: ...
    @property
    def input_plots(self) -> int: ...
    @property
    def mean_amplitude_db(self) -> float: ...
    @property
    def noise_plots(self) -> int: ...
    @property
    def plot_overflow(self) -> bool: ...
    @property
    def plots_dropped(self) -> int: ...
    @property
    def plots_in_dropped_clusters(self) -> int: ...
    @property
    def processed_plots(self) -> int: ...
    @property
    def skipped_nonfinite(self) -> int: ...

class Clusterer:
    """
    A configured clusterer: capacities fixed at construction, one process() call per frame.
    """
    def __init__(
        self,
        max_plots: typing.SupportsInt | typing.SupportsIndex,
        max_clusters: typing.SupportsInt | typing.SupportsIndex,
        params: ClusterParams,
    ) -> None: ...
    def process(
        self,
        x: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        y: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        amplitude: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    ) -> tuple:
        """
        Clusters one frame: returns (labels int32, features structured array, stats).
        """
    def set_params(self, params: ClusterParams) -> None: ...
    @property
    def max_clusters(self) -> int: ...
    @property
    def max_plots(self) -> int: ...
    @property
    def params(self) -> ClusterParams: ...

class EgoParams:
    """
    Tunables of the ego-motion area (static/moving separation, ego-velocity fit and filter, moving
    flags and the filter frame for a moving radar), as one flat struct. Defaults are the C++ defaults; see docs/ego.md.
    """
    def __init__(self) -> None: ...
    def validate(self) -> None:
        """
        Raises StatusError naming the first invalid field.
        """
    @property
    def activity_alpha(self) -> float:
        """
        EMA gain of a track's Doppler activity (mean compensated vr^2).
        """
    @activity_alpha.setter
    def activity_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def activity_latch(self) -> bool:
        """
        A track already moving stays moving on speed and consistency alone.
        """
    @activity_latch.setter
    def activity_latch(self, arg1: bool) -> None: ...
    @property
    def activity_min_plots(self) -> int:
        """
        Plots a track must have shown before its Doppler activity counts.
        """
    @activity_min_plots.setter
    def activity_min_plots(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def activity_rms_mps(self) -> float:
        """
        RMS compensated Doppler above which a track is Doppler-active (m/s).
        """
    @activity_rms_mps.setter
    def activity_rms_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def claim_margin_m(self) -> float:
        """
        Unclaimed plots within this distance of a confirmed moving track's box count as moving (m; < 0: off).
        """
    @claim_margin_m.setter
    def claim_margin_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def covariance_sigma_floor_mps(self) -> float:
        """
        Lower bound of the fit's residual sigma in its covariance (m/s).
        """
    @covariance_sigma_floor_mps.setter
    def covariance_sigma_floor_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def delta_v0_mps(self) -> float:
        """
        Moving threshold of eq. (12) for a static radar (m/s).
        """
    @delta_v0_mps.setter
    def delta_v0_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def delta_v_per_sigma(self) -> float:
        """
        Growth of delta_v with the estimated ego velocity's standard deviation along the line of sight (sigmas).
        """
    @delta_v_per_sigma.setter
    def delta_v_per_sigma(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def delta_v_per_speed(self) -> float:
        """
        Growth of delta_v with |ego speed| (m/s per m/s).
        """
    @delta_v_per_speed.setter
    def delta_v_per_speed(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def delta_v_per_tangential(self) -> float:
        """
        Growth of delta_v with the ego speed across the line of sight.
        """
    @delta_v_per_tangential.setter
    def delta_v_per_tangential(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def direction_gap_rad(self) -> float:
        """
        Inlier azimuths further apart than this are distinct directions (rad).
        """
    @direction_gap_rad.setter
    def direction_gap_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def doppler_mean_alpha(self) -> float:
        """
        Per-frame forgetting of a track's decayed mean compensated Doppler.
        """
    @doppler_mean_alpha.setter
    def doppler_mean_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def doppler_mean_min_mps(self) -> float:
        """
        |mean compensated Doppler| a track needs for that evidence (m/s).
        """
    @doppler_mean_min_mps.setter
    def doppler_mean_min_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def doppler_mean_significance(self) -> float:
        """
        z^2 of a track's mean compensated Doppler against static needed as moving evidence (0: off).
        """
    @doppler_mean_significance.setter
    def doppler_mean_significance(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def doppler_sigma_mps(self) -> float:
        """
        Sigma of the Doppler consistency statistic D (m/s).
        """
    @doppler_sigma_mps.setter
    def doppler_sigma_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def doppler_veto(self) -> float:
        """
        D at or above: the track's speed is not moving evidence.
        """
    @doppler_veto.setter
    def doppler_veto(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def doppler_veto_moving(self) -> float:
        """
        D at or above: a track already moving loses its speed evidence (>= doppler_veto).
        """
    @doppler_veto_moving.setter
    def doppler_veto_moving(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def estimate_from_radar(self) -> bool:
        """
        Estimate the ego motion from the plots when none is given.
        """
    @estimate_from_radar.setter
    def estimate_from_radar(self, arg1: bool) -> None: ...
    @property
    def filter_accel_sigma_mps2(self) -> float:
        """
        Ego-velocity filter: 1-sigma velocity change per second (m/s^2).
        """
    @filter_accel_sigma_mps2.setter
    def filter_accel_sigma_mps2(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def filter_frame(self) -> str:
        """
        Where the tracker's filter lives for a moving radar: 'world' or 'radar'.
        """
    @filter_frame.setter
    def filter_frame(self, arg1: str) -> None: ...
    @property
    def filter_gate(self) -> float:
        """
        Chi-square (2 dof) gate on the innovation.
        """
    @filter_gate.setter
    def filter_gate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def filter_max_rejects(self) -> int:
        """
        Consecutive gated fits before the filter re-initialises.
        """
    @filter_max_rejects.setter
    def filter_max_rejects(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def max_condition(self) -> float:
        """
        Larger condition number (poor azimuth spread): unreliable.
        """
    @max_condition.setter
    def max_condition(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_directions(self) -> int:
        """
        Fewer distinct inlier directions: unreliable.
        """
    @min_directions.setter
    def min_directions(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def min_inlier_fraction(self) -> float:
        """
        Lower inlier fraction: unreliable.
        """
    @min_inlier_fraction.setter
    def min_inlier_fraction(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_inliers(self) -> int:
        """
        Fewer inliers: unreliable.
        """
    @min_inliers.setter
    def min_inliers(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def moving_alpha(self) -> float:
        """
        EMA gain of a track's moving evidence.
        """
    @moving_alpha.setter
    def moving_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_ground_speed_mps(self) -> float:
        """
        Smoothed ground speed above which speed is moving evidence (m/s).
        """
    @moving_ground_speed_mps.setter
    def moving_ground_speed_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def moving_min_ego_speed_mps(self) -> float:
        """
        Slower radar: tracks keep the tracker's own moving flag (m/s).
        """
    @moving_min_ego_speed_mps.setter
    def moving_min_ego_speed_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def moving_off_fraction(self) -> float:
        """
        Smoothed evidence at which the moving flag turns off.
        """
    @moving_off_fraction.setter
    def moving_off_fraction(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_on_fraction(self) -> float:
        """
        Smoothed evidence at which the moving flag turns on.
        """
    @moving_on_fraction.setter
    def moving_on_fraction(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_velocity_alpha(self) -> float:
        """
        EMA gain of a track's ground velocity for the moving evidence.
        """
    @moving_velocity_alpha.setter
    def moving_velocity_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_velocity_significance(self) -> float:
        """
        v^T P_v^-1 v a track's smoothed ground velocity needs to count as fast, P_v the tracker's velocity covariance (0: off).
        """
    @moving_velocity_significance.setter
    def moving_velocity_significance(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def ransac_inlier_threshold_mps(self) -> float:
        """
        Inlier when |V_r - V_static| is below this (m/s).
        """
    @ransac_inlier_threshold_mps.setter
    def ransac_inlier_threshold_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def ransac_iterations(self) -> int:
        """
        Number of RANSAC minimal samples (fixed).
        """
    @ransac_iterations.setter
    def ransac_iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def ransac_min_pair_sine(self) -> float:
        """
        Skip sample pairs with |sin(az_i - az_j)| below this.
        """
    @ransac_min_pair_sine.setter
    def ransac_min_pair_sine(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def ransac_seed(self) -> int:
        """
        PRNG seed, re-used every frame.
        """
    @ransac_seed.setter
    def ransac_seed(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def smooth(self) -> bool:
        """
        Filter the estimated ego velocity over frames.
        """
    @smooth.setter
    def smooth(self, arg1: bool) -> None: ...

class TrackerParams:
    """
    Tunables of the tracker (cpp/include/fmcwtrack/track/tracker_params.hpp) by their flat names; defaults are the C++ defaults.
    """

    associator: str
    birth_exclusion_enabled: bool
    box_centre_enabled: bool
    containment_enabled: bool
    containment_moving_only: bool
    duplicates_enabled: bool
    extent_match_enabled: bool
    extent_memory_enabled: bool
    fragments_enabled: bool
    hold_out_enabled: bool
    merged_coast_enabled: bool
    motion_enabled: bool
    moving_merge_enabled: bool
    solver: str
    static_extent_enabled: bool
    static_merge_enabled: bool
    stop_model_enabled: bool
    @staticmethod
    def paper() -> TrackerParams:
        """
        The paper's Algorithm 2 alone: every extended-object rule disabled.
        """
    def __init__(self) -> None: ...
    def validate(self) -> None:
        """
        Raises StatusError naming the first invalid field.
        """
    @property
    def accel_psd_m2_per_s3(self) -> float: ...
    @accel_psd_m2_per_s3.setter
    def accel_psd_m2_per_s3(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def acceptance_gate(self) -> float: ...
    @acceptance_gate.setter
    def acceptance_gate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def amplitude_tau_s(self) -> float: ...
    @amplitude_tau_s.setter
    def amplitude_tau_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def area_thres_m2(self) -> float: ...
    @area_thres_m2.setter
    def area_thres_m2(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def birth_exclusion_m(self) -> float: ...
    @birth_exclusion_m.setter
    def birth_exclusion_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def box_centre_weight(self) -> float: ...
    @box_centre_weight.setter
    def box_centre_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def confirm_hits(self) -> int: ...
    @confirm_hits.setter
    def confirm_hits(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def confirm_max_s(self) -> float: ...
    @confirm_max_s.setter
    def confirm_max_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def confirm_window(self) -> int: ...
    @confirm_window.setter
    def confirm_window(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def containment_min_area_m2(self) -> float: ...
    @containment_min_area_m2.setter
    def containment_min_area_m2(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def containment_weight(self) -> float: ...
    @containment_weight.setter
    def containment_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def d_thres_m(self) -> float: ...
    @d_thres_m.setter
    def d_thres_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def duplicate_speed_mps(self) -> float: ...
    @duplicate_speed_mps.setter
    def duplicate_speed_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def extent_match_anchor_speed_mps(self) -> float: ...
    @extent_match_anchor_speed_mps.setter
    def extent_match_anchor_speed_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def extent_match_min_area_m2(self) -> float: ...
    @extent_match_min_area_m2.setter
    def extent_match_min_area_m2(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def extent_match_min_speed_mps(self) -> float: ...
    @extent_match_min_speed_mps.setter
    def extent_match_min_speed_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def extent_memory_s(self) -> float: ...
    @extent_memory_s.setter
    def extent_memory_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fov_max_azimuth_rad(self) -> float: ...
    @fov_max_azimuth_rad.setter
    def fov_max_azimuth_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fov_max_range_m(self) -> float: ...
    @fov_max_range_m.setter
    def fov_max_range_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fov_min_range_m(self) -> float: ...
    @fov_min_range_m.setter
    def fov_min_range_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fragment_margin_m(self) -> float: ...
    @fragment_margin_m.setter
    def fragment_margin_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def gnn_gate_chi2(self) -> float: ...
    @gnn_gate_chi2.setter
    def gnn_gate_chi2(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def hold_out_max_speed_mps(self) -> float: ...
    @hold_out_max_speed_mps.setter
    def hold_out_max_speed_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def init_box_sigma_m(self) -> float: ...
    @init_box_sigma_m.setter
    def init_box_sigma_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def init_pos_sigma_m(self) -> float: ...
    @init_pos_sigma_m.setter
    def init_pos_sigma_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_coast_s(self) -> float: ...
    @max_coast_s.setter
    def max_coast_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def meas_azimuth_sigma_rad(self) -> float: ...
    @meas_azimuth_sigma_rad.setter
    def meas_azimuth_sigma_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def meas_box_sigma_m(self) -> float: ...
    @meas_box_sigma_m.setter
    def meas_box_sigma_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def meas_pos_sigma_m(self) -> float: ...
    @meas_pos_sigma_m.setter
    def meas_pos_sigma_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def meas_vr_sigma_mps(self) -> float: ...
    @meas_vr_sigma_mps.setter
    def meas_vr_sigma_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def merged_coast_s(self) -> float: ...
    @merged_coast_s.setter
    def merged_coast_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def motion_occupied_radius_m(self) -> float: ...
    @motion_occupied_radius_m.setter
    def motion_occupied_radius_m(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def motion_start_travel_m(self) -> float: ...
    @motion_start_travel_m.setter
    def motion_start_travel_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def motion_static_accel_psd_m2_per_s3(self) -> float: ...
    @motion_static_accel_psd_m2_per_s3.setter
    def motion_static_accel_psd_m2_per_s3(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def motion_static_coast_s(self) -> float: ...
    @motion_static_coast_s.setter
    def motion_static_coast_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def motion_stopped_accel_psd_m2_per_s3(self) -> float: ...
    @motion_stopped_accel_psd_m2_per_s3.setter
    def motion_stopped_accel_psd_m2_per_s3(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def motion_stopped_coast_s(self) -> float: ...
    @motion_stopped_coast_s.setter
    def motion_stopped_coast_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def motion_velocity_sigma_scale(self) -> float: ...
    @motion_velocity_sigma_scale.setter
    def motion_velocity_sigma_scale(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def moving_duplicate_max_hits(self) -> int: ...
    @moving_duplicate_max_hits.setter
    def moving_duplicate_max_hits(
        self, arg1: typing.SupportsInt | typing.SupportsIndex
    ) -> None: ...
    @property
    def moving_hysteresis_mps(self) -> float: ...
    @moving_hysteresis_mps.setter
    def moving_hysteresis_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_merge_margin_m(self) -> float: ...
    @moving_merge_margin_m.setter
    def moving_merge_margin_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_merge_min_doppler_mps(self) -> float: ...
    @moving_merge_min_doppler_mps.setter
    def moving_merge_min_doppler_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def moving_merge_speed_mps(self) -> float: ...
    @moving_merge_speed_mps.setter
    def moving_merge_speed_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_significance(self) -> float: ...
    @moving_significance.setter
    def moving_significance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def moving_speed_mps(self) -> float: ...
    @moving_speed_mps.setter
    def moving_speed_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def shape_psd_m2_per_s(self) -> float: ...
    @shape_psd_m2_per_s.setter
    def shape_psd_m2_per_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def static_extent_doppler_mps(self) -> float: ...
    @static_extent_doppler_mps.setter
    def static_extent_doppler_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def static_extent_gap_m(self) -> float: ...
    @static_extent_gap_m.setter
    def static_extent_gap_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def static_extent_line_width_m(self) -> float: ...
    @static_extent_line_width_m.setter
    def static_extent_line_width_m(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def static_extent_max_length_m(self) -> float: ...
    @static_extent_max_length_m.setter
    def static_extent_max_length_m(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def static_extent_max_width_m(self) -> float: ...
    @static_extent_max_width_m.setter
    def static_extent_max_width_m(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def static_extent_min_length_m(self) -> float: ...
    @static_extent_min_length_m.setter
    def static_extent_min_length_m(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def static_merge_margin_m(self) -> float: ...
    @static_merge_margin_m.setter
    def static_merge_margin_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def static_merge_speed_mps(self) -> float: ...
    @static_merge_speed_mps.setter
    def static_merge_speed_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def stop_model_min_age_s(self) -> float: ...
    @stop_model_min_age_s.setter
    def stop_model_min_age_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def stop_model_velocity_sigma_mps(self) -> float: ...
    @stop_model_velocity_sigma_mps.setter
    def stop_model_velocity_sigma_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def tangential_prior_sigma_mps(self) -> float: ...
    @tangential_prior_sigma_mps.setter
    def tangential_prior_sigma_mps(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def v_thres_mps(self) -> float: ...
    @v_thres_mps.setter
    def v_thres_mps(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_amplitude(self) -> float: ...
    @w_amplitude.setter
    def w_amplitude(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_area(self) -> float: ...
    @w_area.setter
    def w_area(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_distance(self) -> float: ...
    @w_distance.setter
    def w_distance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_overlap(self) -> float: ...
    @w_overlap.setter
    def w_overlap(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_velocity(self) -> float: ...
    @w_velocity.setter
    def w_velocity(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def xi(self) -> float: ...
    @xi.setter
    def xi(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class TrackerCapacity:
    """
    Sizes fixed when the tracker is built.
    """

    diagnostics: bool
    def __init__(self) -> None: ...
    @property
    def max_clusters(self) -> int: ...
    @max_clusters.setter
    def max_clusters(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def max_tracks(self) -> int: ...
    @max_tracks.setter
    def max_tracks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class PerceptionChain:
    """
    The chain of stages for one radar (cpp/include/fmcwtrack/chain.hpp): [ego motion] -> clustering
    (Algorithm 1) -> tracking (Algorithm 2). ``step_plots`` runs a frame of plots through it; ``step``
    tracks (n, 12) cluster-feature arrays alone. With ``ego_params`` (an EgoParams) the ego-motion
    stage is on: radial velocities compensated before the clustering, the filter in the world (or
    radar) frame, moving flags from the plots; without it the ego motion given to a step goes
    straight to the tracker.
    """
    def __init__(
        self,
        capacity: TrackerCapacity,
        params: TrackerParams,
        cluster_params: ClusterParams = ...,
        ego_params: typing.Any = None,
        max_plots: typing.SupportsInt | typing.SupportsIndex = 1024,
    ) -> None: ...
    def diagnostics(self) -> dict:
        """
        Similarity split by term for the last frame (needs capacity.diagnostics).
        """
    def reset(self) -> None:
        """
        Drops every track, the ego state and the time base.
        """
    def step(
        self,
        features: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        time: typing.SupportsFloat | typing.SupportsIndex,
        ego: typing.Any = None,
    ) -> dict:
        """
        One frame: features (n, 12) in ClusterFeatures order (px, py, vr, area, amplitude, bx_max, bx_min, by_max, by_min, count, range, azimuth). Returns a dict of arrays.
        """
    def step_plots(
        self,
        x: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        y: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        amplitude: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        time: typing.SupportsFloat | typing.SupportsIndex,
        ego: typing.Any = None,
    ) -> dict:
        """
        One frame of plots; ego (vx, vy, yaw_rate) or None. Returns a dict of arrays.
        """
    @property
    def ego_motion(self) -> bool:
        """
        Whether the ego-motion stage is on.
        """
    @property
    def last_step_ns(self) -> int:
        """
        Wall time of the last C++ step alone (benchmarks).
        """
    @property
    def max_plots(self) -> int:
        """
        Plots per frame the clustering holds now.
        """
    @property
    def next_id(self) -> int: ...
    @property
    def num_tracks(self) -> int: ...

def angle_spectrum(
    data: numpy.ndarray, params: DetectorParams = ...
) -> numpy.typing.NDArray[numpy.float32]:
    """
    FFT beam power (snapshot (V,)) or Capon spectrum (covariance (V, V)) in dB on the grid sin_i = 2 (i - P/2) / P.
    """

def board_names() -> list[str]:
    """
    Names of the board presets.
    """

def ca_cfar_pfa(
    scale: typing.SupportsFloat | typing.SupportsIndex,
    cells: typing.SupportsInt | typing.SupportsIndex,
    shape: typing.SupportsInt | typing.SupportsIndex,
) -> float: ...
def ca_cfar_scale(
    pfa: typing.SupportsFloat | typing.SupportsIndex,
    cells: typing.SupportsInt | typing.SupportsIndex,
    shape: typing.SupportsInt | typing.SupportsIndex,
) -> float: ...
def cfar(
    power: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    elements: typing.SupportsInt | typing.SupportsIndex,
    params: DetectorParams = ...,
) -> tuple[typing.Any, numpy.typing.NDArray[numpy.float32]]:
    """
    CFAR alone on a linear (range, Doppler) power map -> (hit mask, noise estimate).
    """

def cluster_features_dtype() -> numpy.dtype[typing.Any]:
    """
    The structured dtype of cluster feature rows (mirrors the C++ ClusterFeatures).
    """

def compute_cluster_features(
    x: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    amplitude: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    labels: typing.Annotated[numpy.typing.ArrayLike, numpy.int32],
    num_clusters: typing.SupportsInt | typing.SupportsIndex,
    min_box_range_m: typing.SupportsFloat | typing.SupportsIndex,
    min_box_azimuth_rad: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.ndarray:
    """
    Eq. (1) features of labelled plots (label k < num_clusters; others ignored).
    """

def decode_dca1000_frame(
    raw: typing.Annotated[numpy.typing.ArrayLike, numpy.int16],
    chirps: typing.SupportsInt | typing.SupportsIndex,
    rx: typing.SupportsInt | typing.SupportsIndex,
    samples: typing.SupportsInt | typing.SupportsIndex,
    iq_swap: bool,
) -> numpy.typing.NDArray[numpy.complex64]:
    """
    Decodes one frame of int16 LVDS data into a complex64 cube (chirp, rx, sample).
    """

def ego_estimate(
    x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64],
    times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    params: EgoParams,
) -> dict:
    """
    Ego velocity per frame from the plots (RANSAC + least squares, then the filter when params.smooth). Frame f holds plots offsets[f]:offsets[f+1]. Returns a dict of arrays.
    """

def ego_integrate_poses(
    time: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    vx: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    vy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    yaw_rate: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> tuple[
    numpy.typing.NDArray[numpy.float64],
    numpy.typing.NDArray[numpy.float64],
    numpy.typing.NDArray[numpy.float64],
]:
    """
    Radar poses (x, y, yaw) per frame, integrated exactly for the mean twist of each interval.
    """

def ego_separate_static(
    x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64],
    ego_vx: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ego_vy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    params: EgoParams,
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
    """
    Compensated radial velocities (V_r - V_static) and the moving mask (eq. 12), per frame.
    """

def ego_to_radar(
    x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_yaw: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    World-frame points -> radar frame, one pose per point.
    """

def ego_to_world(
    x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    pose_yaw: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Radar-frame points -> world frame, one pose per point.
    """

def encode_dca1000_frame(
    cube: typing.Annotated[numpy.typing.ArrayLike, numpy.complex64], iq_swap: bool
) -> numpy.typing.NDArray[numpy.int16]:
    """
    Encodes a complex64 cube (chirp, rx, sample) as int16 LVDS data (rounded, saturated).
    """

def estimate_angles(data: numpy.ndarray, params: DetectorParams = ...) -> list:
    """
    Angle peaks [(sin_az, rel_db, bin)] of a snapshot (FFT) or a covariance (Capon).
    """

def linear_sum_assignment(
    cost: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], maximize: bool = False
) -> tuple:
    """
    Optimal rectangular assignment (Jonker-Volgenant), same contract as scipy.optimize.linear_sum_assignment: returns (row_ind, col_ind).
    """

def make_window(
    kind: str, n: typing.SupportsInt | typing.SupportsIndex
) -> numpy.typing.NDArray[numpy.float32]: ...
def parse_ti_cfg(text: str, source: str = "<cfg>") -> RadarConfig:
    """
    Parses TI mmWave SDK CLI config text; errors name source:line: field.
    """

def parse_ti_cfg_processing(text: str, source: str = "<cfg>") -> dict:
    """
    The clutterRemoval / calibDcRangeSig commands of a TI .cfg (present keys only).
    """

def ti_cfg_lines(text: str) -> dict:
    """
    Line numbers of channelCfg, compRangeBiasAndRxChanPhase, slot chirps.
    """

DETECTION_DTYPE: numpy.dtypes.VoidDType
__version__: str = "0.1.0"
fft_backend: str = "fftw"
