"""The Foxglove WebSocket server (loopback only): a client gets every advertised channel and at
least one message on each; the message contents decode with Foxglove's protobuf schemas."""

from __future__ import annotations

import asyncio
import json
import socket
import struct
import threading

import numpy as np
import pytest

from fmcwtrack.io import schema

pytest.importorskip("foxglove")
websockets = pytest.importorskip("websockets")

from fmcwtrack.live.publish import Publisher, parse_ws_url  # noqa: E402


def _free_tcp_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def _frame_rows():
    det = np.zeros(3, schema.DETECTIONS_DTYPE)
    det["x"], det["y"], det["velocity"], det["amplitude"] = [1, 2, 3], [5, 6, 7], [1, -1, 0], 20
    trk = np.zeros(1, schema.TRACKS_DTYPE)
    trk["track_id"], trk["status"], trk["moving"] = 7, "confirmed", 1
    trk["x"], trk["y"], trk["vx"], trk["vy"] = 1.5, 5.5, 0.5, 2.0
    trk["xmin"], trk["xmax"], trk["ymin"], trk["ymax"] = 1, 2, 5, 6
    return det, trk


async def _client(url, expect_topics, timeout=10.0):
    got = {}
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], close_timeout=0.5) as ws:
        channels = {}
        subscribed = False

        async def loop():
            nonlocal subscribed
            while True:
                msg = await ws.recv()
                if isinstance(msg, str):
                    m = json.loads(msg)
                    if m.get("op") == "advertise":
                        for c in m["channels"]:
                            channels[c["id"]] = c
                        if not subscribed and set(expect_topics) <= {
                            c["topic"] for c in channels.values()
                        }:
                            subs = [
                                {"id": i + 1, "channelId": cid} for i, cid in enumerate(channels)
                            ]
                            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                            subscribed = {s["id"]: channels[s["channelId"]] for s in subs}
                elif msg[0] == 0x01 and subscribed:  # message data
                    sub_id = struct.unpack_from("<I", msg, 1)[0]
                    topic = subscribed[sub_id]["topic"]
                    got.setdefault(topic, bytes(msg[13:]))
                    if set(expect_topics) <= set(got):
                        return

        await asyncio.wait_for(loop(), timeout)
    return channels, got


def test_websocket_client_receives_every_channel():
    port = _free_tcp_port()
    url = f"ws://127.0.0.1:{port}"
    pub = Publisher(range_doppler=True)
    pub.serve(url)
    det, trk = _frame_rows()
    stop = threading.Event()

    def produce():
        k = 0
        while not stop.is_set():
            pub.frame(k, 0.05 * k, det, trk, {"latency_ms": 1.0}, np.zeros((8, 4)) + k)
            k += 1
            stop.wait(0.02)

    t = threading.Thread(target=produce)
    t.start()
    topics = [
        "/radar/points",
        "/radar/tracks",
        "/radar/range_doppler",
        "/fmcwtrack/detections",
        "/fmcwtrack/tracks",
        "/fmcwtrack/stats",
    ]
    try:
        channels, got = asyncio.run(_client(url, topics))
    finally:
        stop.set()
        t.join()
        pub.close()
    by_topic = {c["topic"]: c for c in channels.values()}
    assert set(by_topic) == set(topics)
    assert by_topic["/radar/points"]["schemaName"] == "foxglove.PointCloud"
    assert by_topic["/radar/tracks"]["schemaName"] == "foxglove.SceneUpdate"
    assert by_topic["/radar/range_doppler"]["schemaName"] == "foxglove.RawImage"
    assert set(got) == set(topics)
    rows = json.loads(got["/fmcwtrack/detections"])
    assert rows["x"] == [1.0, 2.0, 3.0] and rows["velocity"] == [1.0, -1.0, 0.0]

    # The protobuf payloads decode with the schema the server advertised.
    from foxglove.messages import PointCloud  # noqa: F401
    from mcap.records import Schema
    from mcap_protobuf.decoder import DecoderFactory

    pc = by_topic["/radar/points"]
    import base64

    sch = Schema(
        id=1, name=pc["schemaName"], encoding="protobuf", data=base64.b64decode(pc["schema"])
    )
    decode = DecoderFactory().decoder_for("protobuf", sch)
    cloud = decode(got["/radar/points"])
    assert cloud.frame_id == "radar" and cloud.point_stride == 20
    names = [f.name for f in cloud.fields]
    assert names == ["x", "y", "z", "velocity", "amplitude"]
    pts = np.frombuffer(cloud.data, "<f4").reshape(-1, 5)
    np.testing.assert_array_equal(pts[:, 0], [1, 2, 3])
    np.testing.assert_array_equal(pts[:, 3], [1, -1, 0])


def test_ws_url_parsing():
    from fmcwtrack.errors import FmcwtrackError

    assert parse_ws_url("ws://127.0.0.1:8765") == ("127.0.0.1", 8765)
    for bad in ("http://x:1", "ws://nohost", "ws://h:port", "ws://h:70000"):
        with pytest.raises(FmcwtrackError, match="--foxglove"):
            parse_ws_url(bad)


def test_scene_update_has_boxes_ids_arrows_and_motion_state(tmp_path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    pub = Publisher()
    pub.record(tmp_path / "s.mcap")
    det, trk = _frame_rows()
    pub.frame(0, 0.0, det, trk)
    pub.close()
    with open(tmp_path / "s.mcap", "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        ((_, _, _, msg),) = list(r.iter_decoded_messages(topics=["/radar/tracks"]))
    (ent,) = msg.entities
    assert ent.id == "track/7" and ent.frame_id == "radar"
    assert {kv.key: kv.value for kv in ent.metadata} == {
        "id": "7",
        "status": "confirmed",
        "motion": "moving",
    }
    (cube,) = ent.cubes
    assert (cube.pose.position.x, cube.pose.position.y) == (1.5, 5.5)
    (arrow,) = ent.arrows
    yaw = 2 * np.arctan2(arrow.pose.orientation.z, arrow.pose.orientation.w)
    assert yaw == pytest.approx(np.arctan2(2.0, 0.5))
    assert ent.texts[0].text.startswith("7 moving confirmed")
    assert len(msg.deletions) == 1
