"""The real-time chain: a bounded frame queue between reception and processing.

Reception (a socket or serial thread) calls ``LivePipeline.submit``; it never blocks: when the
queue (``queue_frames`` deep) is full, the frame is dropped whole and counted in
``dropped_frames``. A worker thread takes frames from the queue, runs detection (raw frames) and
the tracker, and publishes. Latency per frame = time from the arrival of the packet that
completed the frame (or of the serial chunk that completed the TLV frame) to the tracks being
published.

What the tracker sees equals what the CSV files hold: detections and tracks are rounded to the
CSV's 9 significant digits before use, so a live run gives the same tracks as ``detect`` ->
``track`` on the same data. As in ``track``, a frame without detections is not a tracker step
(the detections file has no row for it).
"""

from __future__ import annotations

import dataclasses
import queue
import sys
import threading
import time

import numpy as np

from ..io import schema
from .outputs import quantize_rows


@dataclasses.dataclass
class LatencyStats:
    """Per-frame latencies in seconds (a bounded ring of the last ``capacity``)."""

    capacity: int = 1 << 16
    count: int = 0

    def __post_init__(self):
        self._ring = np.zeros(self.capacity)

    def add(self, seconds: float) -> None:
        self._ring[self.count % self.capacity] = seconds
        self.count += 1

    def values(self, last: int | None = None) -> np.ndarray:
        n = min(self.count, self.capacity)
        if last is not None:
            n = min(n, last)
        if self.count <= self.capacity and last is None:
            return self._ring[: self.count].copy()
        idx = (self.count - n + np.arange(n)) % self.capacity
        return self._ring[idx]

    def summary(self, last: int | None = None) -> dict:
        v = self.values(last)
        if v.size == 0:
            return {"frames": 0}
        return {
            "frames": int(v.size),
            "median_ms": float(np.median(v) * 1e3),
            "p99_ms": float(np.percentile(v, 99) * 1e3),
            "max_ms": float(v.max() * 1e3),
        }


@dataclasses.dataclass
class Item:
    """One frame handed from reception to processing."""

    index: int  # stream frame index (byte count // frame bytes, or the TLV frame number)
    arrival: float  # time.perf_counter() of the packet that completed it
    incomplete: bool
    lost_bytes: int = 0
    raw: bytes | None = None  # DCA1000 frame bytes
    detections: np.ndarray | None = None  # already detected (UART path)


class FrameSource:
    """Turns an ``Item`` into detections: raw DCA1000 frames through the ``Detector``."""

    def __init__(self, config, detect_params=None, iq_swap: bool | None = None, amplitude="snr"):
        from .. import _core
        from ..detect import Detector

        self._core = _core
        self.config = config
        self.detector = Detector(config, detect_params)
        self.iq_swap = bool(config.iq_swap if iq_swap is None else iq_swap)
        self.shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
        self.amplitude = amplitude
        self.period = float(config.frame_period_s)

    def detections(self, frame: int, item: Item) -> np.ndarray:
        from ..detect import to_detections_schema

        raw = np.frombuffer(item.raw, dtype="<i2")
        cube = self._core.decode_dca1000_frame(raw, *self.shape, self.iq_swap)
        d = self.detector.process(cube)
        return to_detections_schema(d, frame, frame * self.period, self.amplitude)

    def range_doppler_db(self) -> np.ndarray:
        return 10.0 * np.log10(np.maximum(self.detector.power_map(), 1e-30))


class LivePipeline:
    def __init__(
        self,
        tracker,
        source: FrameSource | None = None,
        publisher=None,
        writers=None,
        queue_frames: int = 3,
        first_index: int | None = None,
        range_doppler: bool = False,
        raw_to_mcap: bool = False,
        stats_every_s: float | None = None,
        max_frames: int | None = None,
        quiet: bool = False,
        frame_time=None,
    ):
        self.tracker = tracker
        self.source = source
        self.publisher = publisher
        self.writers = writers
        self.queue: queue.Queue = queue.Queue(maxsize=max(1, int(queue_frames)))
        self.first_index = first_index
        self.range_doppler = range_doppler
        self.raw_to_mcap = raw_to_mcap
        self.stats_every_s = stats_every_s
        self.max_frames = max_frames
        self.quiet = quiet
        self.frame_time = frame_time  # frame -> seconds, for detections made upstream
        self.latency = LatencyStats()
        self.received_frames = 0
        self.dropped_frames = 0  # dropped because processing was behind
        self.processed_frames = 0
        self.incomplete_frames = 0
        self.track_ids: set[int] = set()
        self.error: BaseException | None = None
        self.done = threading.Event()  # max_frames reached
        self._empty_tracks = np.zeros(0, dtype=schema.TRACKS_DTYPE)
        self._worker = threading.Thread(target=self._run, name="fmcwtrack-process", daemon=True)
        self._last_stats = time.perf_counter()
        self._last_drop_note = 0.0

    def start(self) -> None:
        self._worker.start()

    # -- reception side (never blocks) ---------------------------------------------------------
    def submit(self, item: Item) -> None:
        if self.max_frames is not None and self.received_frames >= self.max_frames:
            self.done.set()
            return
        self.received_frames += 1
        try:
            self.queue.put_nowait(item)
        except queue.Full:
            self.dropped_frames += 1
            now = time.perf_counter()
            if not self.quiet and now - self._last_drop_note > 1.0:
                self._last_drop_note = now
                sys.stderr.write(
                    f"fmcwtrack live: processing is behind: {self.dropped_frames} frame(s) "
                    "dropped so far\n"
                )
        if self.max_frames is not None and self.received_frames >= self.max_frames:
            self.done.set()

    def finish(self, timeout: float | None = None) -> None:
        """No more frames: processes what is queued, then the worker ends."""
        self.queue.put(None)
        self._worker.join(timeout)

    # -- processing side -----------------------------------------------------------------------
    def _run(self) -> None:
        try:
            while True:
                item = self.queue.get()
                if item is None:
                    return
                self._process(item)
        except BaseException as e:  # reported by the owner
            self.error = e
            # Keep draining so that submit() never sees a queue that stays full for ever.
            while self.queue.get() is not None:
                pass

    def _process(self, item: Item) -> None:
        if self.first_index is None:
            self.first_index = item.index
        frame = item.index - self.first_index
        if item.detections is not None:
            det = item.detections
        else:
            det = self.source.detections(frame, item)
        det = quantize_rows(det)
        t = float(det["time"][0]) if det.size else self._time_of(frame)
        if det.size:
            tracks = quantize_rows(self.tracker.step(det, t, frame=frame))
        else:
            tracks = self._empty_tracks
        if tracks.size:
            self.track_ids.update(int(i) for i in np.unique(tracks["track_id"]))
        if item.incomplete:
            self.incomplete_frames += 1
        if self.writers is not None:
            self.writers.write(det, tracks)
        if self.publisher is not None:
            rd = self.source.range_doppler_db() if self.range_doppler and self.source else None
            raw = (
                (item.raw, item.lost_bytes, item.incomplete)
                if self.raw_to_mcap and item.raw is not None
                else None
            )
            latency_so_far = time.perf_counter() - item.arrival
            stats = {
                "latency_ms": latency_so_far * 1e3,
                "incomplete": bool(item.incomplete),
                "lost_bytes": int(item.lost_bytes),
                "dropped_frames": int(self.dropped_frames),
                "detections": int(det.size),
                "tracks": int(tracks.size),
            }
            self.publisher.frame(frame, t, det, tracks, stats, rd, raw)
        self.latency.add(time.perf_counter() - item.arrival)
        self.processed_frames += 1
        if self.stats_every_s is not None:
            now = time.perf_counter()
            if now - self._last_stats >= self.stats_every_s:
                self._last_stats = now
                s = self.latency.summary(last=64)
                sys.stderr.write(
                    f"fmcwtrack live: frame {frame}: {self.processed_frames} processed, "
                    f"{self.dropped_frames} dropped, {self.incomplete_frames} incomplete, "
                    f"latency median {s.get('median_ms', 0):.1f} ms p99 "
                    f"{s.get('p99_ms', 0):.1f} ms (last {s['frames']})\n"
                )

    def _time_of(self, frame: int) -> float:
        if self.frame_time is not None:
            return float(self.frame_time(frame))
        return frame * self.source.period

    def summary(self) -> dict:
        return {
            "received_frames": self.received_frames,
            "processed_frames": self.processed_frames,
            "dropped_frames": self.dropped_frames,
            "incomplete_frames": self.incomplete_frames,
            "tracks": len(self.track_ids),
            "latency": self.latency.summary(),
        }
