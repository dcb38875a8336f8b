"""tp-log export --mcap: a log written here with known values (in two parts, as
`tp-log record --split-mb` writes them), exported, read back with the official MCAP reader, checked
channel by channel against the log."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import lcm
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import tp
from tp_foxglove import export as exp

T0_US = 1_700_000_000_000_000


def heartbeat(process, seq):
    m = tp.heartbeat_t()
    m.utime, m.seq, m.process, m.state = T0_US + seq, seq, process, tp.heartbeat_t.RUNNING
    m.status, m.period_target_s = "", 0.001
    return m


def haptic(side, i):
    m = tp.haptic_state_t()
    m.utime, m.seq, m.side = T0_US + i, i, side
    m.p_WE_W = [1.0 + 0.01 * i, -0.5 if side == 0 else 0.5, 1.0]
    m.quat_WE = [1.0, 0.0, 0.0, 0.0]
    m.p_PN_P = [0.2, 0.3 if side == 0 else -0.3, 0.0]
    m.manipulability = 0.5 + i
    m.r_opt = 0.42
    m.f_operator_W = [float("nan"), 1.0, 2.0, 3.0, 4.0, 5.0]   # NaN must come out as null
    return m


def platform(i):
    m = tp.platform_state_t()
    m.utime, m.seq, m.x, m.y, m.psi = T0_US + i, i, 0.1 * i, 0.2, 0.5
    return m


def remote(i):
    m = tp.remote_state_t()
    m.utime, m.seq, m.base_x, m.base_y, m.base_psi = T0_US + i, i, -1.0, 2.0, 0.25
    m.p_WH_left, m.p_WH_right = [0.1, 0.2, 0.9], [0.1, -0.2, 0.9]
    box = tp.remote_object_t()
    box.name, box.p, box.quat = "box", [0.3, 0.0, 1.0 + 0.01 * i], [1.0, 0.0, 0.0, 0.0]
    m.objects, m.num_objects = [box], 1
    return m


class McapExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tp_mcap_")
        cls.log = os.path.join(cls.dir, "log.lcm")
        log = lcm.EventLog(cls.log, "w", overwrite=True)
        cls.events = {}   # channel -> [(utime, encoded)]
        t = T0_US

        def write(channel, msg_or_bytes):
            nonlocal t
            t += 1000
            data = msg_or_bytes if isinstance(msg_or_bytes, bytes) else msg_or_bytes.encode()
            log.write_event(t, channel, data)
            cls.events.setdefault(channel, []).append((t, data))

        for i in range(50):
            if i == 25:   # the second part: log.001.lcm
                log.close()
                log = lcm.EventLog(os.path.join(cls.dir, "log.001.lcm"), "w", overwrite=True)
            write("TP_HEARTBEAT", heartbeat("tp-a", i))
            write("TP_HEARTBEAT", heartbeat("tp-b", 1000 + i))
            write("HAPTIC_LEFT_STATE", haptic(0, i))
            write("HAPTIC_RIGHT_STATE", haptic(1, i))
            write("PLATFORM_STATE", platform(i))
            if i % 5 == 0:
                write("REMOTE_STATE", remote(i))
        write("SOMETHING_ELSE", b"12345678 not an lcm type of ours")
        log.close()
        cls.out = os.path.join(cls.dir, "out.mcap")
        cls.proc = subprocess.run([sys.executable, "-m", "tp_foxglove.export", cls.dir, "--mcap",
                                   cls.out], capture_output=True, text=True)
        cls.messages = {}
        cls.schemas = {}
        with open(cls.out, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages():
                cls.messages.setdefault(channel.topic, []).append(message)
                cls.schemas[channel.topic] = (schema, channel)
        cls.proto = {}   # the scene's protobuf messages, decoded by the schemas in the file
        with open(cls.out, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, _, decoded in reader.iter_decoded_messages(topics=["/tf", "/scene"]):
                cls.proto.setdefault(channel.topic, []).append(decoded)

    def test_exits_zero_and_warns_about_the_unknown_channel(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        self.assertIn("SOMETHING_ELSE: 1 messages of an unknown type", self.proc.stderr)

    def test_every_decodable_channel_with_every_message_in_order(self):
        expected = {c: e for c, e in self.events.items() if c != "SOMETHING_ELSE"}
        got = {t: m for t, m in self.messages.items() if not t.startswith("/")}
        self.assertEqual(set(got), set(expected))
        for channel, events in expected.items():
            self.assertEqual(len(got[channel]), len(events), channel)
            self.assertEqual([m.log_time for m in got[channel]], [t * 1000 for t, _ in events])

    def test_schemas_are_json_schemas_named_by_lcm_type(self):
        schema, channel = self.schemas["HAPTIC_LEFT_STATE"]
        self.assertEqual(schema.name, "tp.haptic_state_t")
        self.assertEqual(schema.encoding, "jsonschema")
        self.assertEqual(channel.message_encoding, "json")
        s = json.loads(schema.data)
        self.assertEqual(list(s["properties"])[:2], ["utime", "seq"])
        self.assertEqual(s["properties"]["q"]["maxItems"], 7)
        objects = json.loads(self.schemas["REMOTE_STATE"][0].data)["properties"]["objects"]
        self.assertEqual(objects["items"]["properties"]["name"]["type"], "string")

    def test_decoded_values_match_the_log(self):
        for channel, events in self.events.items():
            if channel == "SOMETHING_ELSE":
                continue
            cls = {"TP_HEARTBEAT": tp.heartbeat_t, "HAPTIC_LEFT_STATE": tp.haptic_state_t,
                   "HAPTIC_RIGHT_STATE": tp.haptic_state_t, "PLATFORM_STATE": tp.platform_state_t,
                   "REMOTE_STATE": tp.remote_state_t}[channel]
            for (_, data), m in zip(events, self.messages[channel]):
                truth, got = cls.decode(data), json.loads(m.data)
                self.assertEqual(got["seq"], truth.seq)
                self.assertEqual(got["utime"], truth.utime)
        hb = [json.loads(m.data)["process"] for m in self.messages["TP_HEARTBEAT"]]
        self.assertEqual(hb.count("tp-a"), 50)
        left = json.loads(self.messages["HAPTIC_LEFT_STATE"][7].data)
        self.assertAlmostEqual(left["p_WE_W"][0], 1.07)
        self.assertEqual(left["manipulability"], 7.5)
        self.assertIsNone(left["f_operator_W"][0])
        r = json.loads(self.messages["REMOTE_STATE"][2].data)
        self.assertEqual(r["objects"][0]["name"], "box")
        self.assertAlmostEqual(r["objects"][0]["p"][2], 1.10)

    def test_scene_has_every_frame_and_the_entities(self):
        schema, _ = self.schemas["/tf"]
        self.assertEqual(schema.name, "foxglove.FrameTransforms")
        last = self.proto["/tf"][-1]
        frames = {t.child_frame_id: t for t in last.transforms}
        for f in ("P", "W_remote", "handle_left", "handle_right", "arm_base_left", "arm_base_right",
                  "remote_base", "remote_hand_left", "remote_hand_right"):
            self.assertIn(f, frames)
        self.assertAlmostEqual(frames["P"].translation.x, 4.9)
        self.assertAlmostEqual(frames["P"].rotation.z, math.sin(0.25))
        self.assertEqual(frames["arm_base_left"].parent_frame_id, "P")
        self.assertAlmostEqual(frames["remote_base"].translation.y, 2.0)
        self.assertEqual(self.schemas["/scene"][0].name, "foxglove.SceneUpdate")
        update = self.proto["/scene"][-1]
        ids = {e.id for e in update.entities}
        self.assertTrue({"room", "remote_room", "platform_footprint", "remote_base_footprint",
                         "workspace_left", "workspace_right", "box", "platform_trail"} <= ids)
        box = next(e for e in update.entities if e.id == "box")
        self.assertAlmostEqual(box.cubes[0].pose.position.z, 1.45)

    def test_a_missing_session_is_named(self):
        p = subprocess.run([sys.executable, "-m", "tp_foxglove.export", "/no/such/dir", "--mcap",
                            os.path.join(self.dir, "x.mcap")], capture_output=True, text=True)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("/no/such/dir", p.stderr)


if __name__ == "__main__":
    unittest.main()
