"""tp foxglove: the server against a live LCM publisher (lanes on), with a WebSocket client that
speaks the Foxglove protocol: advertised channels, decoded messages, the per-channel rate limit.
Runs on its own LCM port (7780); multicast tests belong in a network namespace of their own."""
import asyncio
import json
import re
import subprocess
import sys
import threading
import time
import unittest

import lcm

import tp
from tp_foxglove import wsclient

URL = "udpm://239.255.76.67:7780?ttl=0&lanes=1"
MAX_RATE_HZ = 20.0
DEADLINE_S = 60.0


def lane_urls():
    out = subprocess.run(["tp-spy", "--lanes", "--lcm-url", URL], capture_output=True, text=True,
                         check=True).stdout
    return dict(line.split() for line in out.splitlines())


class Publisher(threading.Thread):
    """Heartbeats of two processes on the base port, HAPTIC_LEFT_STATE at about 200 Hz on its lane."""

    def __init__(self):
        super().__init__(daemon=True)
        self.base = lcm.LCM(re.sub(r"&lanes=1", "", URL))
        self.lane = lcm.LCM(lane_urls()["HAPTIC_LEFT_STATE"])
        self.stop = threading.Event()

    def run(self):
        i = 0
        while not self.stop.is_set():
            h = tp.haptic_state_t()
            h.utime, h.seq, h.side, h.manipulability = int(time.time() * 1e6), i, 0, 0.25
            h.p_WE_W, h.quat_WE = [1.0, 2.0, 3.0], [1.0, 0.0, 0.0, 0.0]
            self.lane.publish("HAPTIC_LEFT_STATE", h.encode())
            if i % 20 == 0:
                for name in ("tp-a", "tp-b"):
                    m = tp.heartbeat_t()
                    m.utime, m.seq, m.process, m.status = h.utime, i, name, ""
                    self.base.publish("TP_HEARTBEAT", m.encode())
            i += 1
            time.sleep(0.005)


class FoxgloveServer(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = subprocess.Popen(
            [sys.executable, "-m", "tp_foxglove.server", "--lcm-url", URL, "--port", "0",
             "--max-rate", str(MAX_RATE_HZ), "--duration", str(DEADLINE_S + 30)],
            stderr=subprocess.PIPE, text=True)
        line = cls.server.stderr.readline()
        m = re.search(r"ws://[\d.]+:(\d+)", line)
        if not m:
            cls.server.kill()
            raise AssertionError(f"server did not start: {line}{cls.server.stderr.read()}")
        cls.ws_url = f"ws://127.0.0.1:{m.group(1)}"
        cls.publisher = Publisher()
        cls.publisher.start()
        cls.result = asyncio.run(cls.client())

    @classmethod
    def tearDownClass(cls):
        cls.publisher.stop.set()
        cls.server.terminate()
        cls.server.wait(timeout=30)

    @classmethod
    async def client(cls):
        channels, messages, topic_of = {}, {}, {}
        end = time.monotonic() + DEADLINE_S
        want = {"TP_HEARTBEAT", "HAPTIC_LEFT_STATE", "/tf", "/scene"}
        window = None
        async with await wsclient.connect(cls.ws_url, end) as ws:
            protocol = ws.subprotocol
            async for kind, frame in wsclient.frames(ws, end):
                if kind == "json":
                    if frame.get("op") == "advertise":
                        for c in frame["channels"]:
                            channels[c["topic"]] = c
                    missing = [t for t in want if t in channels and t not in topic_of.values()]
                    if missing:
                        ids = await wsclient.subscribe(ws, [channels[t]["id"] for t in missing],
                                                       first_id=len(topic_of) + 1)
                        topic_of.update(zip(ids, missing))
                    continue
                sub_id, t_ns, payload = frame
                messages.setdefault(topic_of[sub_id], []).append((t_ns, payload))
                if window is None and "HAPTIC_LEFT_STATE" in messages:
                    window = time.monotonic()
                if (window is not None and time.monotonic() - window > 3.0
                        and {"TP_HEARTBEAT", "/tf"} <= set(messages)):
                    break
        return protocol, channels, messages

    def test_speaks_the_foxglove_subprotocol(self):
        # The SDK's name for the protocol (the same as foxglove.websocket.v1 in everything else).
        self.assertEqual(self.result[0], "foxglove.sdk.v1")

    def test_advertises_the_lcm_channels_with_their_schemas_and_the_scene(self):
        channels = self.result[1]
        for topic, schema in (("TP_HEARTBEAT", "tp.heartbeat_t"),
                              ("HAPTIC_LEFT_STATE", "tp.haptic_state_t"),
                              ("/tf", "foxglove.FrameTransforms"), ("/scene", "foxglove.SceneUpdate")):
            self.assertIn(topic, channels)
            self.assertEqual(channels[topic]["schemaName"], schema)
        self.assertEqual(channels["TP_HEARTBEAT"]["encoding"], "json")
        self.assertEqual(channels["TP_HEARTBEAT"]["schemaEncoding"], "jsonschema")
        self.assertIn("rx_lost", json.loads(channels["TP_HEARTBEAT"]["schema"])["properties"])

    def test_sends_decoded_messages_of_the_base_port_and_of_a_lane(self):
        messages = self.result[2]
        names = {json.loads(p)["process"] for _, p in messages["TP_HEARTBEAT"]}
        self.assertEqual(names, {"tp-a", "tp-b"})
        h = json.loads(messages["HAPTIC_LEFT_STATE"][-1][1])
        self.assertEqual(h["p_WE_W"], [1.0, 2.0, 3.0])
        self.assertEqual(h["manipulability"], 0.25)
        self.assertIn("/tf", messages)

    def test_keeps_at_most_max_rate_messages_a_second_per_channel(self):
        # The publisher sends about 200 a second; what arrives is spaced by 1/max_rate at least.
        times = [t for t, _ in self.result[2]["HAPTIC_LEFT_STATE"]]
        self.assertGreater(len(times), 3)
        gaps = [b - a for a, b in zip(times, times[1:])]
        self.assertGreaterEqual(min(gaps), int(1e9 / MAX_RATE_HZ))


class LanePorts(unittest.TestCase):
    """Which LCM ports the server keeps open: a lane's port until its channel was seen once, then
    only while a client wants that channel or the 3D scene; the base port always."""

    def test_a_lane_is_open_until_seen_and_then_only_while_wanted(self):
        from tp_foxglove.server import Ports
        base = "udpm://239.255.76.67:7790?ttl=0"
        lanes = {"A": "udpm://239.255.76.67:7791?ttl=0", "B": "udpm://239.255.76.67:7792?ttl=0"}
        ports = Ports(base, lanes, lambda channel, data: None)
        ports.update(set(), False)
        self.assertEqual(set(ports.open), {base, *lanes.values()}, "unseen channels: listening")
        ports.seen.add("A")
        ports.update(set(), False)
        self.assertEqual(set(ports.open), {base, lanes["B"]}, "A seen and unwanted: its port closed")
        ports.update({"A"}, False)
        self.assertIn(lanes["A"], ports.open, "a client wants A: open again")
        ports.seen.add("B")
        ports.update(set(), False)
        self.assertEqual(set(ports.open), {base})
        ports.update(set(), True)
        self.assertEqual(set(ports.open), {base, *lanes.values()}, "the 3D scene needs every lane")


if __name__ == "__main__":
    unittest.main()
