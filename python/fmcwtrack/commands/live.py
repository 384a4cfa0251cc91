"""fmcwtrack live: track a radar in real time, from a DCA1000EVM (raw ADC over UDP) or from the
mmWave SDK demo's UART (TLV point clouds); publish to Foxglove, record to MCAP and CSV."""

from __future__ import annotations

import sys
import time

NAME = "live"
HELP = "track a radar live: DCA1000EVM raw ADC over Ethernet, or the mmWave demo's UART"
DESCRIPTION = (
    "--dca1000: speaks the DCA1000EVM command protocol (system-alive check, FPGA and "
    "record-packet configuration, start/stop recording) on UDP port 4096 and reassembles the "
    "raw-data packets of port 4098 into frames (lost packets zero-filled and counted), then "
    "runs detect and track on each frame. With --radar-cli PORT it also configures the radar "
    "over its CLI UART with --cfg (the .cfg needs lvdsStreamCfg for raw streaming) and starts "
    "and stops both in order, so no mmWave Studio is needed. --uart CLI_PORT --uart-data "
    "DATA_PORT: sends --cfg to the mmWave demo's CLI (checking each Done) and tracks the TLV "
    "point clouds of its data port. Processing runs beside reception; when it falls behind, "
    "whole frames are dropped and counted. Outputs: --detections/--tracks CSV, --mcap (Foxglove "
    "topics, docs/live.md), --foxglove WebSocket server. Ends on Ctrl-C (exit 130), --frames, "
    "or when the stream stops (--idle-timeout)."
)
ORDER = 90
OUTPUTS = ("detections", "tracks", "mcap")

SUPPORTED_BOARDS = ("awr1642boost",)


def add_arguments(p):
    from ._radar import add_iq_swap_arguments

    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--dca1000", action="store_true", help="raw ADC from a DCA1000EVM over Ethernet"
    )
    src.add_argument(
        "--uart",
        metavar="CLI_PORT",
        help="mmWave SDK demo: its CLI serial port (e.g. /dev/ttyACM0)",
    )
    p.add_argument(
        "--uart-data",
        metavar="DATA_PORT",
        help="with --uart: the demo's data serial port (e.g. /dev/ttyACM1)",
    )
    p.add_argument("--cfg", metavar="RADAR.cfg", help="TI mmWave SDK CLI config of the radar")
    p.add_argument(
        "--board",
        metavar="NAME",
        help=f"radar board (accepted: {', '.join(SUPPORTED_BOARDS)}; sets the LVDS lane count)",
    )
    p.add_argument(
        "--radar-cli",
        metavar="PORT",
        help="with --dca1000: configure and start the radar over this CLI serial port with --cfg",
    )
    p.add_argument("--cli-baud", type=int, default=115200, help="CLI UART baud (115200)")
    p.add_argument("--data-baud", type=int, default=921600, help="data UART baud (921600)")
    g = p.add_argument_group("DCA1000 network (TI defaults)")
    g.add_argument("--fpga-ip", default="192.168.33.180", help="DCA1000 IP (192.168.33.180)")
    g.add_argument("--host-ip", default="192.168.33.30", help="this host's IP (192.168.33.30)")
    g.add_argument("--command-port", type=int, default=4096, help="DCA1000 command port (4096)")
    g.add_argument(
        "--host-command-port",
        type=int,
        default=4096,
        help="local command port (4096; 0 = any free port)",
    )
    g.add_argument("--data-port", type=int, default=4098, help="local raw-data port (4098)")
    g.add_argument(
        "--packet-delay-us",
        type=float,
        default=25.0,
        help="DCA1000 inter-packet delay in us (25)",
    )
    g.add_argument(
        "--lvds-lanes", type=int, choices=(2, 4), help="LVDS lanes (2 for xWR16xx/18xx; default 2)"
    )
    g.add_argument(
        "--timeout", type=float, default=2.0, help="seconds to wait for a command answer (2)"
    )
    p.add_argument("--params", metavar="P.toml", help="parameters ([detect], [cluster], [track])")
    p.add_argument("--preset", metavar="NAME", help="a parameter set shipped with fmcwtrack")
    add_iq_swap_arguments(p)
    p.add_argument(
        "--amplitude",
        choices=("snr", "power"),
        default="snr",
        help="amplitude column of the detections: SNR or power, dB (default: snr)",
    )
    p.add_argument("--sdk", choices=("auto", "2", "3"), default="auto", help="UART TLV layout")
    o = p.add_argument_group("outputs")
    o.add_argument("--detections", metavar="D.csv", help="write the detections CSV")
    o.add_argument("--tracks", metavar="T.csv", help="write the tracks CSV")
    o.add_argument("--include-tentative", action="store_true", help="also tentative tracks")
    o.add_argument("--mcap", metavar="OUT.mcap", help="record the Foxglove topics to MCAP")
    o.add_argument(
        "--mcap-raw", action="store_true", help="with --mcap: also record the raw frames"
    )
    o.add_argument(
        "--foxglove",
        nargs="?",
        const="ws://127.0.0.1:8765",
        metavar="ws://HOST:PORT",
        help="serve the topics to Foxglove (default ws://127.0.0.1:8765)",
    )
    o.add_argument(
        "--range-doppler", action="store_true", help="also publish the range-Doppler image"
    )
    r = p.add_argument_group("run")
    r.add_argument("--frames", type=int, metavar="N", help="stop after N frames")
    r.add_argument(
        "--idle-timeout",
        type=float,
        default=5.0,
        help="end when no data came for this many seconds after the stream started (5)",
    )
    r.add_argument(
        "--start-timeout",
        type=float,
        default=10.0,
        help="fail when no data came this many seconds after start (10)",
    )
    r.add_argument(
        "--queue", type=int, default=3, help="frames queued for processing before dropping (3)"
    )
    r.add_argument("--stats", action="store_true", help="print statistics every second")
    r.add_argument("--quiet", action="store_true", help="only errors and the final summary")


def _check_args(args):
    from ..errors import FmcwtrackError

    if args.board is not None and args.board.lower() not in SUPPORTED_BOARDS:
        raise FmcwtrackError(
            f"--board {args.board}: not supported here (known: {', '.join(SUPPORTED_BOARDS)})"
        )
    if args.uart and not args.uart_data:
        raise FmcwtrackError("--uart needs --uart-data DATA_PORT (the demo's second UART)")
    if args.uart and not args.cfg:
        raise FmcwtrackError("--uart needs --cfg RADAR.cfg (sent to the demo's CLI)")
    if args.radar_cli and not args.cfg:
        raise FmcwtrackError("--radar-cli needs --cfg RADAR.cfg")
    if args.radar_cli and not args.dca1000:
        raise FmcwtrackError("--radar-cli goes with --dca1000 (with --uart the CLI is --uart)")
    if args.foxglove:
        from ..live.publish import parse_ws_url

        parse_ws_url(args.foxglove)
    if args.mcap_raw and not args.mcap:
        raise FmcwtrackError("--mcap-raw needs --mcap OUT.mcap")
    if args.frames is not None and args.frames < 1:
        raise FmcwtrackError(f"--frames must be >= 1, got {args.frames}")
    for name in ("idle_timeout", "start_timeout", "timeout"):
        v = getattr(args, name)
        if not (v > 0 and v < 1e6):
            raise FmcwtrackError(f"--{name.replace('_', '-')} must be in (0, 1e6) s, got {v}")
    if not 1 <= args.queue <= 1000:
        raise FmcwtrackError(f"--queue must be in 1..1000, got {args.queue}")
    for name in ("command_port", "host_command_port", "data_port"):
        v = getattr(args, name)
        if not 0 <= v <= 65535:
            raise FmcwtrackError(f"--{name.replace('_', '-')} {v} is not a port (0..65535)")
    import os

    ins = [x for x in (args.cfg, args.params) if x and os.path.exists(x)]
    outs = [x for x in (args.detections, args.tracks, args.mcap) if x]
    for out in outs:
        if os.path.exists(out) and any(os.path.samefile(out, i) for i in ins):
            raise FmcwtrackError(f"{out}: output would overwrite an input")
    if len(set(map(os.path.abspath, outs))) != len(outs):
        raise FmcwtrackError("--detections, --tracks and --mcap must be different files")


def _tracker(args):
    from ..errors import FmcwtrackError
    from ..presets import load_params
    from ..presets import where as params_where
    from ..track import Tracker, TrackParams

    table = load_params(args.params, args.preset)
    where = params_where(args.params, args.preset)
    if "ego" in table:
        raise FmcwtrackError(f"{where}: [ego]: live tracking is for a static radar")
    cluster = None
    if "cluster" in table:
        from ..cluster import ClusterParams

        cluster = ClusterParams.from_mapping(table.get("cluster"), f"{where}: [cluster]")
    track = TrackParams.from_mapping(table.get("track"), f"{where}: [track]")
    return Tracker(track, cluster, include_tentative=args.include_tentative)


def _outputs(args, raw_metadata):
    from ..live.outputs import CsvWriters

    publisher = None
    if args.mcap or args.foxglove:
        from ..live.publish import Publisher

        publisher = Publisher(raw=args.mcap_raw, range_doppler=args.range_doppler)
        publisher.base_ns = time.time_ns()
        if args.foxglove:
            publisher.serve(args.foxglove)
            _say(args, f"Foxglove server on {args.foxglove}")
        if args.mcap:
            publisher.record(args.mcap, raw_metadata)
    writers = None
    if args.detections or args.tracks:
        writers = CsvWriters(args.detections, args.tracks)
    return publisher, writers


def _say(args, msg):
    if not args.quiet:
        sys.stderr.write(f"fmcwtrack live: {msg}\n")


def run(args) -> int:
    _check_args(args)
    # Reception holds the GIL between datagrams; with Python's default 5 ms switch interval the
    # processing thread would wait up to 5 ms each time it needs the GIL back after a C++ call.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.0002)
    try:
        if args.dca1000:
            return _run_dca1000(args)
        return _run_uart(args)
    finally:
        sys.setswitchinterval(interval)


def _wait(args, pipeline, receiver_alive, receiver_error):
    """Main-thread wait; returns normally at the end of the stream or --frames."""
    while receiver_alive():
        if pipeline.done.is_set():
            return
        if pipeline.error is not None:
            raise pipeline.error
        e = receiver_error()
        if e is not None:
            raise e
        time.sleep(0.02)


def _run_dca1000(args) -> int:
    from ..config import RadarConfig
    from ..detect import DetectParams
    from ..errors import FmcwtrackError
    from ..live import protocol as P
    from ..live.dca1000 import DataReceiver, Dca1000Client, open_data_socket
    from ..live.pipeline import FrameSource, Item, LivePipeline
    from ..live.radar_cli import CLI_BAUD, RadarCli, open_serial, read_cfg_text

    cfg_text = read_cfg_text(args.cfg) if args.cfg else None
    config = RadarConfig.from_ti_cfg(args.cfg) if args.cfg else RadarConfig.default()
    config.validate()
    if config.samples_per_chirp % 2:
        raise FmcwtrackError(f"{args.cfg}: samples_per_chirp must be even for DCA1000 data")
    if cfg_text is not None and args.radar_cli and "lvdsStreamCfg" not in cfg_text:
        raise FmcwtrackError(
            f"{args.cfg}: no lvdsStreamCfg line: the radar would not stream raw ADC data to "
            "the DCA1000 (add e.g. 'lvdsStreamCfg -1 0 1 0')"
        )
    detect_params = DetectParams.from_toml(args.params) if args.params else DetectParams()
    tracker = _tracker(args)
    # Configuration errors surface before any device is touched.
    source = FrameSource(config, detect_params, args.iq_swap, args.amplitude)
    frame_bytes = int(config.frame_bytes)
    rate = frame_bytes / config.frame_period_s
    lanes = args.lvds_lanes or 2
    fpga_cfg = P.FpgaConfig(lvds_mode=P.LVDS_2_LANES if lanes == 2 else P.LVDS_4_LANES)
    pkt_cfg = P.PacketConfig(P.MAX_PACKET_BYTES, args.packet_delay_us)
    pkt_cfg.encode()  # validates the delay

    client = Dca1000Client(
        (args.fpga_ip, args.command_port), (args.host_ip, args.host_command_port), args.timeout
    )
    sock = None
    serial_port = None
    radar = None
    publisher = writers = None
    recording = False
    radar_started = False
    interrupted = False
    ok = False
    receiver = None
    pipeline = None
    try:
        client.connect()
        client.configure(fpga_cfg, pkt_cfg)
        try:
            version = client.read_fpga_version()
            _say(args, f"DCA1000 at {client.where}: FPGA {version}")
        except FmcwtrackError:
            pass  # older FPGA images do not answer READ_FPGA_VERSION
        sock, want, got, warning = open_data_socket((args.host_ip, args.data_port), rate)
        if warning:
            sys.stderr.write(f"fmcwtrack: warning: {warning}\n")
        held = []
        if args.radar_cli:
            serial_port = open_serial(args.radar_cli, args.cli_baud if args.cli_baud else CLI_BAUD)
            radar = RadarCli(serial_port, f"radar CLI {args.radar_cli}", args.timeout)
            held = radar.send_cfg(cfg_text, args.cfg, skip_start=True) or ["sensorStart"]
        meta = {
            "cfg": cfg_text or "",
            "chirps_per_frame": str(config.chirps_per_frame),
            "num_rx": str(config.num_rx),
            "samples_per_chirp": str(config.samples_per_chirp),
            "frame_period_s": repr(float(config.frame_period_s)),
            "iq_swap": str(bool(config.iq_swap if args.iq_swap is None else args.iq_swap)),
        }
        publisher, writers = _outputs(args, meta)
        pipeline = LivePipeline(
            tracker,
            source,
            publisher,
            writers,
            queue_frames=args.queue,
            range_doppler=args.range_doppler,
            raw_to_mcap=args.mcap_raw,
            stats_every_s=1.0 if args.stats else None,
            max_frames=args.frames,
            quiet=args.quiet,
        )

        def on_frame(fr, t, incomplete):
            pipeline.submit(Item(fr.index, t, incomplete, fr.lost_bytes, fr.data))

        receiver = DataReceiver(
            sock,
            frame_bytes,
            on_frame,
            P.PacketGuard(),
            idle_timeout_s=args.idle_timeout,
            start_timeout_s=args.start_timeout,
        )
        receiver.stats.rcvbuf_requested, receiver.stats.rcvbuf_granted = want, got
        pipeline.start()
        receiver.start()
        client.start()
        recording = True
        if radar is not None:
            radar.start(held, f"{args.cfg}: sensorStart")
            radar_started = True
        _say(
            args,
            f"recording: {frame_bytes} B frames every {config.frame_period_s * 1e3:g} ms "
            f"({rate / 1e6:.2f} MB/s) on {args.host_ip}:{args.data_port}",
        )
        _wait(args, pipeline, receiver.is_alive, lambda: receiver.error)
        ok = True
    except KeyboardInterrupt:
        interrupted = True
        ok = True
    finally:
        # Stop order: the radar first (no more chirps), then the DCA1000's recording.
        stop_errors = []
        if radar_started:
            try:
                radar.stop()
            except FmcwtrackError as e:
                stop_errors.append(str(e))
        if recording:
            try:
                client.stop()
            except FmcwtrackError as e:
                stop_errors.append(str(e))
        if receiver is not None:
            receiver.stop()
            receiver.join()
        if pipeline is not None:
            pipeline.finish()
        if writers is not None:
            writers.close(keep=ok)
        if publisher is not None:
            publisher.close(keep_recording=ok)
        if sock is not None:
            sock.close()
        if serial_port is not None:
            serial_port.close()
        client.close()
        for e in stop_errors:
            sys.stderr.write(f"fmcwtrack: warning: {e}\n")
    if pipeline is None or receiver is None:  # interrupted during start-up
        sys.stderr.write("fmcwtrack live: interrupted during start-up\n")
        return 130
    if pipeline.error is not None:
        raise pipeline.error
    if receiver.error is not None:
        raise receiver.error
    _report_dca1000(args, receiver, pipeline, client, interrupted)
    if not interrupted and receiver.stats.packets == 0:
        raise FmcwtrackError(
            f"no data arrived on {args.host_ip}:{args.data_port} within {args.start_timeout:g} s "
            f"of RECORD_START (DCA1000 at {client.where}; check the radar's lvdsStreamCfg and "
            "that it was started)"
        )
    return 130 if interrupted else 0


def _report_dca1000(args, receiver, pipeline, client, interrupted):
    st = receiver.stats
    rep = receiver.reassembler.report
    g = receiver.guard.report
    s = pipeline.summary()
    lat = s["latency"]
    end = "interrupted (Ctrl-C): DCA1000 told to stop" if interrupted else receiver.end_reason
    lines = [
        f"end: {end}",
        f"packets: {st.packets} received, lost {rep.lost_packets} ({rep.lost_bytes} bytes "
        f"zero-filled), {rep.reordered_packets} reordered, {rep.duplicate_packets} duplicate, "
        f"{rep.late_packets} late, {g.skipped} implausible skipped (oversize {g.oversize_packets}, "
        f"sequence jumps {g.sequence_jumps}, byte-count jumps {g.byte_count_jumps}, backwards "
        f"{g.byte_count_backwards}, short {g.short_packets})",
        f"frames: {s['received_frames']} received, {s['processed_frames']} processed, "
        f"{s['dropped_frames']} dropped (processing behind), {s['incomplete_frames']} incomplete",
    ]
    if st.stream_stopped_mid_frame:
        lines.append("the stream stopped mid-frame: the last frame was completed with zeros")
    if lat.get("frames"):
        lines.append(
            f"latency (last packet -> tracks out): median {lat['median_ms']:.2f} ms, p99 "
            f"{lat['p99_ms']:.2f} ms, max {lat['max_ms']:.2f} ms over {lat['frames']} frames"
        )
    lines.append(f"tracks: {s['tracks']} ids")
    for ev in client.event_messages():
        lines.append(f"DCA1000 {ev}")
    if st.rcvbuf_requested:
        lines.append(f"receive buffer: {st.rcvbuf_granted} bytes ({st.rcvbuf_requested} asked for)")
    for line in lines:
        sys.stderr.write(f"fmcwtrack live: {line}\n")


def _run_uart(args) -> int:
    import threading

    from ..config import RadarConfig
    from ..errors import FmcwtrackError
    from ..io.ti_tlv import TlvStreamParser, doppler_resolution_from_config, tlv_detections
    from ..live.pipeline import Item, LivePipeline
    from ..live.radar_cli import RadarCli, open_serial, read_cfg_text

    cfg_text = read_cfg_text(args.cfg)
    config = RadarConfig.from_ti_cfg(args.cfg)
    period = float(config.frame_period_s)
    tracker = _tracker(args)
    sdk = None if args.sdk == "auto" else int(args.sdk)
    parser = TlvStreamParser(sdk, doppler_resolution_from_config(config), source=args.uart_data)
    cli_port = open_serial(args.uart, args.cli_baud)
    data_port = None
    publisher = writers = None
    pipeline = None
    started = False
    interrupted = False
    ok = False
    reader = None
    stop_reader = threading.Event()
    state = {"first": None, "error": None, "end": "", "bytes": 0, "last": None}
    try:
        data_port = open_serial(args.uart_data, args.data_baud)
        publisher, writers = _outputs(args, {"cfg": cfg_text})
        pipeline = LivePipeline(
            tracker,
            None,
            publisher,
            writers,
            queue_frames=args.queue,
            first_index=0,
            stats_every_s=1.0 if args.stats else None,
            max_frames=args.frames,
            quiet=args.quiet,
            frame_time=lambda f: (f - (state["first"] or 0)) * period,
        )

        def read_loop():
            try:
                t_open = time.perf_counter()
                while not stop_reader.is_set():
                    chunk = data_port.read(4096)
                    now = time.perf_counter()
                    if not chunk:
                        if state["last"] is None:
                            if now - t_open > args.start_timeout:
                                state["end"] = f"no data for {args.start_timeout:g} s"
                                return
                        elif now - state["last"] > args.idle_timeout:
                            state["end"] = (
                                f"the stream stopped (no data for {args.idle_timeout:g} s)"
                            )
                            return
                        continue
                    state["last"] = now
                    state["bytes"] += len(chunk)
                    for fr in parser.feed(chunk):
                        _submit_tlv(fr, now)
                state["end"] = state["end"] or "stopped"
            except Exception as e:  # reported by the main thread
                state["error"] = e

        def _submit_tlv(fr, now):
            if state["first"] is None:
                state["first"] = fr.frame_number
            det = tlv_detections([fr])
            det["time"] = (fr.frame_number - state["first"]) * period
            pipeline.submit(Item(fr.frame_number, now, False, detections=det))

        reader = threading.Thread(target=read_loop, name="uart-rx", daemon=True)
        pipeline.start()
        reader.start()
        radar = RadarCli(cli_port, f"radar CLI {args.uart}", args.timeout)
        radar.send_cfg(cfg_text, args.cfg)
        started = True
        _say(args, f"{args.cfg} sent to {args.uart}; reading TLV frames from {args.uart_data}")
        _wait(args, pipeline, reader.is_alive, lambda: state["error"])
        ok = True
    except KeyboardInterrupt:
        interrupted = True
        ok = True
    finally:
        stop_reader.set()
        if reader is not None:
            reader.join(2)
        if started:
            try:
                RadarCli(cli_port, f"radar CLI {args.uart}", args.timeout).stop()
            except FmcwtrackError as e:
                sys.stderr.write(f"fmcwtrack: warning: {e}\n")
        if pipeline is not None:
            pipeline.finish()
        if writers is not None:
            writers.close(keep=ok)
        if publisher is not None:
            publisher.close(keep_recording=ok)
        cli_port.close()
        if data_port is not None:
            data_port.close()
    if state["error"] is not None:
        raise state["error"]
    if pipeline is None:  # interrupted during start-up
        sys.stderr.write("fmcwtrack live: interrupted during start-up\n")
        return 130
    if pipeline.error is not None:
        raise pipeline.error
    parser.finish()
    rep = parser.report
    s = pipeline.summary()
    lat = s["latency"]
    end = "interrupted (Ctrl-C): radar told to stop" if interrupted else state["end"]
    lines = [
        f"end: {end or 'stopped'}",
        f"UART: {state['bytes']} bytes, {rep.frames} TLV frames, {rep.bad_frames} bad "
        f"(resynchronised), {rep.skipped_bytes} bytes skipped, {rep.truncated_bytes} truncated",
        f"frames: {s['received_frames']} received, {s['processed_frames']} processed, "
        f"{s['dropped_frames']} dropped (processing behind)",
        f"tracks: {s['tracks']} ids",
    ]
    if lat.get("frames"):
        lines.insert(
            3,
            f"latency (last byte -> tracks out): median {lat['median_ms']:.2f} ms, p99 "
            f"{lat['p99_ms']:.2f} ms over {lat['frames']} frames",
        )
    for p in rep.problems[:3]:
        lines.append(f"UART problem: {p}")
    for line in lines:
        sys.stderr.write(f"fmcwtrack live: {line}\n")
    if not interrupted and rep.frames == 0:
        raise FmcwtrackError(f"{args.uart_data}: no TLV frame arrived ({state['end']})")
    return 130 if interrupted else 0
